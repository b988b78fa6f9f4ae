#!/usr/bin/env python3
"""glean-sim serve's interfaces checked with outside tools: a Python grpcio client (messages from
protoc --python_out), gRPC health and reflection, and the Prometheus exposition parsed by
prometheus_client's parser and linted by promtool."""

import argparse
import csv
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import unittest
import urllib.request

ARGS = None


class SimulatorApiTest(unittest.TestCase):

    @classmethod
    def setUpClass(cls):
        import grpc
        cls.work = tempfile.mkdtemp(prefix='simulator_api_test_')
        here = os.path.dirname(os.path.abspath(__file__))
        subprocess.run(['protoc', '-I' + ARGS.proto_dir, '--python_out=' + cls.work,
                        'glean/v1/model.proto', 'glean/v1/planner.proto',
                        'glean/v1/simulator.proto'], check=True)
        subprocess.run(['protoc', '-I' + os.path.join(ARGS.proto_dir, 'grpc/health/v1'),
                        '--python_out=' + cls.work, 'health.proto'], check=True)
        subprocess.run(['protoc', '-I' + here, '--python_out=' + cls.work,
                        'reflection_v1alpha.proto'], check=True)
        sys.path.insert(0, cls.work)
        port_file = os.path.join(cls.work, 'ports.txt')
        cls.log = open(os.path.join(cls.work, 'sim.log'), 'w')
        cls.sim = subprocess.Popen(
            [ARGS.sim, 'serve', '--host=127.0.0.1', '--port=0', '--metrics_address=127.0.0.1:0',
             '--port_file=' + port_file], stderr=cls.log)
        ports = {}
        for _ in range(3000):
            if os.path.exists(port_file):
                with open(port_file) as f:
                    ports = dict(line.split('=') for line in f.read().split())
                break
            if cls.sim.poll() is not None:
                break
            time.sleep(0.01)
        if 'grpc_port' not in ports:
            raise RuntimeError('glean-sim serve did not start; see ' + cls.log.name)
        cls.metrics_port = int(ports['metrics_port'])
        cls.channel = grpc.insecure_channel('127.0.0.1:' + ports['grpc_port'])

    @classmethod
    def tearDownClass(cls):
        cls.channel.close()
        cls.sim.send_signal(signal.SIGTERM)
        cls.sim.wait(timeout=60)
        cls.log.close()
        shutil.rmtree(cls.work, ignore_errors=True)

    def unary(self, method, request, response_class):
        call = self.channel.unary_unary(method, request_serializer=type(request).SerializeToString,
                                        response_deserializer=response_class.FromString)
        return call(request, timeout=60)

    def samples(self):
        from prometheus_client.parser import text_string_to_metric_families
        url = 'http://127.0.0.1:%d/metrics' % self.metrics_port
        with urllib.request.urlopen(url, timeout=30) as response:
            text = response.read().decode()
        out = {}
        for family in text_string_to_metric_families(text):
            for s in family.samples:
                out[(s.name, tuple(sorted(s.labels.items())))] = s.value
        return out, text

    def test_health_and_reflection(self):
        import health_pb2
        import reflection_v1alpha_pb2 as refl
        health = self.unary('/grpc.health.v1.Health/Check', health_pb2.HealthCheckRequest(),
                            health_pb2.HealthCheckResponse)
        self.assertEqual(health.status, health_pb2.HealthCheckResponse.SERVING)
        call = self.channel.stream_stream(
            '/grpc.reflection.v1alpha.ServerReflection/ServerReflectionInfo',
            request_serializer=refl.ServerReflectionRequest.SerializeToString,
            response_deserializer=refl.ServerReflectionResponse.FromString)
        responses = list(call(iter([refl.ServerReflectionRequest(list_services='')]), timeout=30))
        services = {s.name for s in responses[0].list_services_response.service}
        self.assertIn('glean.v1.Simulator', services)

    def test_execute_a_demonstration_and_watch_the_metrics(self):
        from glean.v1 import simulator_pb2, planner_pb2
        with open(os.path.join(ARGS.data, 'test.csv')) as f:
            rows = list(csv.reader(f))
        plan = planner_pb2.Trajectory(steps=len(rows) - 1)
        for row in rows[1:]:
            plan.values.extend(float(v) for v in row[1:18])
        with open(os.path.join(ARGS.data, 'test_scenes.csv')) as f:
            scene_row = list(csv.DictReader(f))[0]
        scene = simulator_pb2.Scene(
            blocks=[simulator_pb2.Point2(x_cm=float(scene_row['block%d_x_cm' % b]),
                                         y_cm=float(scene_row['block%d_y_cm' % b])) for b in (0, 1)],
            discs=[simulator_pb2.Point2(x_cm=float(scene_row['disc%d_x_cm' % d]),
                                        y_cm=float(scene_row['disc%d_y_cm' % d])) for d in (0, 1)],
            task=simulator_pb2.Task(block=int(scene_row['task_block']),
                                    disc=int(scene_row['task_disc'])))
        before, _ = self.samples()
        report = self.unary('/glean.v1.Simulator/ExecutePlan',
                            simulator_pb2.ExecutePlanRequest(scene=scene, plan=plan),
                            simulator_pb2.EpisodeReport)
        self.assertTrue(report.success)
        self.assertEqual(len(report.blocks), 2)
        after, text = self.samples()

        def delta(name, **labels):
            key = (name, tuple(sorted(labels.items())))
            return after.get(key, 0) - before.get(key, 0)

        self.assertEqual(delta('glean_sim_episodes_total', outcome='success'), 1)
        self.assertEqual(delta('glean_sim_episode_duration_seconds_count'), 1)
        self.assertGreater(delta('glean_sim_simulated_seconds_total'), 8.0)
        lint = subprocess.run(['promtool', 'check', 'metrics'], input=text.encode(),
                              capture_output=True)
        self.assertEqual(lint.returncode, 0, lint.stdout.decode() + lint.stderr.decode())

    def test_bad_plan_names_the_field(self):
        import grpc
        from glean.v1 import simulator_pb2, planner_pb2
        request = simulator_pb2.ExecutePlanRequest(plan=planner_pb2.Trajectory(steps=3))
        with self.assertRaises(grpc.RpcError) as caught:
            self.unary('/glean.v1.Simulator/ExecutePlan', request, simulator_pb2.EpisodeReport)
        self.assertEqual(caught.exception.code(), grpc.StatusCode.INVALID_ARGUMENT)
        self.assertIn('scene.blocks: 0 given, need 2', caught.exception.details())


def main():
    global ARGS
    parser = argparse.ArgumentParser()
    parser.add_argument('--sim', required=True)
    parser.add_argument('--proto_dir', required=True)
    parser.add_argument('--data', required=True)
    ARGS, rest = parser.parse_known_args()
    unittest.main(argv=[sys.argv[0]] + rest, verbosity=2)


if __name__ == '__main__':
    main()
