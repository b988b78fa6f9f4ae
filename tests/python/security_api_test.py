#!/usr/bin/env python3
"""glean-server over TLS with bearer tokens, from grpcio: grpc.ssl_channel_credentials with the
test CA, the token in the 'authorization' metadata, and health and reflection without a token."""

import argparse
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import unittest

sys.dont_write_bytecode = True  # no __pycache__ beside the sources
from planner_api_test import generate_messages  # noqa: E402

ARGS = None
USER_TOKEN = 'python-user-token-0123456789'


class SecurityApiTest(unittest.TestCase):

    @classmethod
    def setUpClass(cls):
        import grpc
        cls.work = tempfile.mkdtemp(prefix='security_api_test_')
        generate_messages(ARGS.proto_dir, os.path.dirname(os.path.abspath(__file__)), cls.work)
        certs = os.path.join(cls.work, 'certs')
        subprocess.run(['bash', ARGS.make_certs, certs], check=True, stdout=subprocess.DEVNULL)
        repo = os.path.join(cls.work, 'repo', 'branching', '1')
        os.makedirs(repo)
        shutil.copy(ARGS.model, os.path.join(repo, 'model.pb'))
        tokens = os.path.join(cls.work, 'tokens')
        with open(tokens, 'w') as f:
            f.write('python ' + USER_TOKEN + '\n')
        port_file = os.path.join(cls.work, 'ports.txt')
        cls.log = open(os.path.join(cls.work, 'server.log'), 'w')
        cls.server = subprocess.Popen(
            [ARGS.server, '--model_repository=' + os.path.join(cls.work, 'repo'),
             '--host=127.0.0.1', '--port=0', '--metrics_address=127.0.0.1:0',
             '--poll_interval=0', '--port_file=' + port_file,
             '--tls_cert=' + os.path.join(certs, 'server.pem'),
             '--tls_key=' + os.path.join(certs, 'server.key'),
             '--auth_token_file=' + tokens], stderr=cls.log)
        ports = {}
        for _ in range(3000):
            if os.path.exists(port_file):
                with open(port_file) as f:
                    ports = dict(line.split('=') for line in f.read().split())
                break
            if cls.server.poll() is not None:
                break
            time.sleep(0.01)
        if 'grpc_port' not in ports:
            raise RuntimeError('glean-server did not start; see ' + cls.log.name)
        with open(os.path.join(certs, 'ca.pem'), 'rb') as f:
            cls.ca = f.read()
        cls.address = '127.0.0.1:%d' % int(ports['grpc_port'])
        cls.channel = grpc.secure_channel(cls.address,
                                          grpc.ssl_channel_credentials(root_certificates=cls.ca))

    @classmethod
    def tearDownClass(cls):
        cls.channel.close()
        cls.server.send_signal(signal.SIGTERM)
        cls.server.wait(timeout=60)
        cls.log.close()
        shutil.rmtree(cls.work, ignore_errors=True)

    def list_models(self, metadata):
        from glean.v1 import planner_pb2
        call = self.channel.unary_unary(
            '/glean.v1.Planner/ListModels',
            request_serializer=planner_pb2.ListModelsRequest.SerializeToString,
            response_deserializer=planner_pb2.ListModelsResponse.FromString)
        return call(planner_pb2.ListModelsRequest(), metadata=metadata, timeout=30)

    def test_a_bearer_token_in_metadata_lists_the_models(self):
        response = self.list_models([('authorization', 'Bearer ' + USER_TOKEN)])
        self.assertEqual([m.name for m in response.models], ['branching'])

    def test_without_or_with_a_wrong_token_the_call_is_unauthenticated(self):
        import grpc
        for metadata in ([], [('authorization', 'Bearer ' + USER_TOKEN + 'x')]):
            with self.assertRaises(grpc.RpcError) as raised:
                self.list_models(metadata)
            self.assertEqual(raised.exception.code(), grpc.StatusCode.UNAUTHENTICATED)

    def test_a_plaintext_channel_is_refused(self):
        import grpc
        from glean.v1 import planner_pb2
        with grpc.insecure_channel(self.address) as plain:
            call = plain.unary_unary(
                '/glean.v1.Planner/ListModels',
                request_serializer=planner_pb2.ListModelsRequest.SerializeToString,
                response_deserializer=planner_pb2.ListModelsResponse.FromString)
            with self.assertRaises(grpc.RpcError) as raised:
                call(planner_pb2.ListModelsRequest(),
                     metadata=[('authorization', 'Bearer ' + USER_TOKEN)], timeout=10)
            self.assertEqual(raised.exception.code(), grpc.StatusCode.UNAVAILABLE)

    def test_health_and_reflection_answer_without_a_token(self):
        import health_pb2
        import reflection_v1alpha_pb2 as refl
        check = self.channel.unary_unary(
            '/grpc.health.v1.Health/Check',
            request_serializer=health_pb2.HealthCheckRequest.SerializeToString,
            response_deserializer=health_pb2.HealthCheckResponse.FromString)
        for service in ('', 'glean.v1.Planner', 'glean.v1.PlannerAdmin'):
            response = check(health_pb2.HealthCheckRequest(service=service), timeout=30)
            self.assertEqual(response.status, health_pb2.HealthCheckResponse.SERVING, service)
        info = self.channel.stream_stream(
            '/grpc.reflection.v1alpha.ServerReflection/ServerReflectionInfo',
            request_serializer=refl.ServerReflectionRequest.SerializeToString,
            response_deserializer=refl.ServerReflectionResponse.FromString)
        responses = list(info(iter([refl.ServerReflectionRequest(list_services='')]), timeout=30))
        services = {s.name for s in responses[0].list_services_response.service}
        self.assertIn('glean.v1.Planner', services)


def main():
    global ARGS
    parser = argparse.ArgumentParser()
    parser.add_argument('--server', required=True)
    parser.add_argument('--model', required=True)
    parser.add_argument('--proto_dir', required=True)
    parser.add_argument('--make_certs', required=True)
    ARGS, rest = parser.parse_known_args()
    unittest.main(argv=[sys.argv[0]] + rest, verbosity=2)


if __name__ == '__main__':
    main()
