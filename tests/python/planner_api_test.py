#!/usr/bin/env python3
"""glean-server's interfaces checked with outside tools: a Python grpcio client (messages from
protoc --python_out, no generated service code), gRPC health and reflection, and the Prometheus
exposition parsed by prometheus_client's parser and linted by promtool."""

import argparse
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


def generate_messages(proto_dir, test_dir, out_dir):
    """Python message classes for the planner API, health and reflection."""
    subprocess.run(['protoc', '-I' + proto_dir, '--python_out=' + out_dir,
                    'glean/v1/model.proto', 'glean/v1/planner.proto'], check=True)
    # Flat module names: a generated 'grpc' package would shadow grpcio's.
    subprocess.run(['protoc', '-I' + os.path.join(proto_dir, 'grpc/health/v1'),
                    '--python_out=' + out_dir, 'health.proto'], check=True)
    subprocess.run(['protoc', '-I' + test_dir, '--python_out=' + out_dir,
                    'reflection_v1alpha.proto'], check=True)
    sys.path.insert(0, out_dir)


class PlannerApiTest(unittest.TestCase):

    @classmethod
    def setUpClass(cls):
        import grpc  # noqa: F401  (fail early with a clear message if grpcio is missing)
        cls.work = tempfile.mkdtemp(prefix='planner_api_test_')
        generate_messages(ARGS.proto_dir, os.path.dirname(os.path.abspath(__file__)),
                          cls.work)
        repo = os.path.join(cls.work, 'repo', 'branching', '1')
        os.makedirs(repo)
        shutil.copy(ARGS.model, os.path.join(repo, 'model.pb'))
        port_file = os.path.join(cls.work, 'ports.txt')
        cls.log = open(os.path.join(cls.work, 'server.log'), 'w')
        cls.server = subprocess.Popen(
            [ARGS.server, '--model_repository=' + os.path.join(cls.work, 'repo'),
             '--host=127.0.0.1', '--port=0', '--metrics_address=127.0.0.1:0',
             '--poll_interval=0', '--port_file=' + port_file], stderr=cls.log)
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
        cls.grpc_port = int(ports['grpc_port'])
        cls.metrics_port = int(ports['metrics_port'])
        cls.channel = grpc.insecure_channel('127.0.0.1:%d' % cls.grpc_port)

    @classmethod
    def tearDownClass(cls):
        cls.channel.close()
        cls.server.send_signal(signal.SIGTERM)
        cls.server.wait(timeout=60)
        cls.log.close()
        shutil.rmtree(cls.work, ignore_errors=True)

    def unary(self, method, request, response_class):
        call = self.channel.unary_unary(method, request_serializer=type(request).SerializeToString,
                                        response_deserializer=response_class.FromString)
        return call(request, timeout=30)

    def plan(self, request):
        from glean.v1 import planner_pb2
        call = self.channel.unary_stream('/glean.v1.Planner/Plan',
                                         request_serializer=planner_pb2.PlanRequest.SerializeToString,
                                         response_deserializer=planner_pb2.PlanEvent.FromString)
        return list(call(request, timeout=60))

    def request(self, iterations=40, candidates=8):
        from glean.v1 import planner_pb2
        return planner_pb2.PlanRequest(
            model='branching', initial=[0.5, 0.05], goal=[0.2, 0.8],
            options=planner_pb2.PlanOptions(iterations=iterations, candidates=candidates,
                                            progress_interval=10, seed=5))

    def scrape(self):
        url = 'http://127.0.0.1:%d/metrics' % self.metrics_port
        with urllib.request.urlopen(url, timeout=30) as response:
            return response.read().decode()

    def samples(self):
        from prometheus_client.parser import text_string_to_metric_families
        out = {}
        for family in text_string_to_metric_families(self.scrape()):
            for s in family.samples:
                out[(s.name, tuple(sorted(s.labels.items())))] = s.value
        return out

    def test_health_is_serving(self):
        import health_pb2
        response = self.unary('/grpc.health.v1.Health/Check', health_pb2.HealthCheckRequest(),
                              health_pb2.HealthCheckResponse)
        self.assertEqual(response.status, health_pb2.HealthCheckResponse.SERVING)

    def test_reflection_lists_and_describes_the_planner(self):
        import reflection_v1alpha_pb2 as refl
        from google.protobuf import descriptor_pb2
        call = self.channel.stream_stream(
            '/grpc.reflection.v1alpha.ServerReflection/ServerReflectionInfo',
            request_serializer=refl.ServerReflectionRequest.SerializeToString,
            response_deserializer=refl.ServerReflectionResponse.FromString)
        responses = list(call(iter([
            refl.ServerReflectionRequest(list_services=''),
            refl.ServerReflectionRequest(file_containing_symbol='glean.v1.Planner')]),
            timeout=30))
        services = {s.name for s in responses[0].list_services_response.service}
        self.assertIn('glean.v1.Planner', services)
        self.assertIn('glean.v1.PlannerAdmin', services)
        self.assertIn('grpc.health.v1.Health', services)
        files = [descriptor_pb2.FileDescriptorProto.FromString(b)
                 for b in responses[1].file_descriptor_response.file_descriptor_proto]
        planner = [f for f in files if f.name == 'glean/v1/planner.proto']
        self.assertEqual(len(planner), 1)
        methods = {m.name: m for m in planner[0].service[0].method}
        self.assertEqual(set(methods), {'ListModels', 'GetModel', 'Plan', 'CancelPlan', 'Control'})
        self.assertTrue(methods['Plan'].server_streaming)
        self.assertTrue(methods['Control'].client_streaming)
        self.assertTrue(methods['Control'].server_streaming)

    def test_list_models_and_plan_from_python(self):
        from glean.v1 import planner_pb2
        models = self.unary('/glean.v1.Planner/ListModels', planner_pb2.ListModelsRequest(),
                            planner_pb2.ListModelsResponse)
        self.assertEqual([m.name for m in models.models], ['branching'])
        self.assertEqual([d.name for d in models.models[0].architecture.dims], ['x', 'y'])
        events = self.plan(self.request())
        kinds = [e.WhichOneof('event') for e in events]
        self.assertEqual(kinds, ['accepted'] + ['progress'] * 4 + ['result'])
        result = events[-1].result
        self.assertEqual(result.plan.steps, 30)
        self.assertEqual(len(result.plan.values), 60)
        self.assertEqual(list(result.plan.names), ['x', 'y'])
        self.assertEqual(result.iterations, 40)
        # Held frames change the plan; the first frame's y held over frames 1..8.
        held_request = self.request()
        held_request.options.hold_frames = 8
        held_request.options.hold_dims.append(1)
        held = self.plan(held_request)[-1].result
        self.assertNotEqual(list(held.plan.values), list(result.plan.values))
        drift = lambda plan: max(abs(plan.values[2 * k + 1] - 0.05) for k in range(1, 9))
        self.assertLess(drift(held.plan), drift(result.plan))

    def test_warm_start_is_sent_only_when_set(self):
        from glean.v1 import planner_pb2
        self.assertFalse(planner_pb2.PlanOptions().HasField('warm_start'))
        warm_request = self.request()
        warm_request.options.warm_start = True
        self.assertTrue(warm_request.options.HasField('warm_start'))
        warm = self.plan(warm_request)[-1].result
        cold_request = self.request()
        cold_request.options.warm_start = False  # said, and the same as unset for a plan
        cold = self.plan(cold_request)[-1].result
        unset = self.plan(self.request())[-1].result
        self.assertEqual(warm.iterations, 40)
        self.assertEqual(list(cold.plan.values), list(unset.plan.values))
        self.assertNotEqual(list(warm.plan.values), list(unset.plan.values))

    def test_bad_request_names_the_field(self):
        import grpc
        request = self.request()
        request.initial.append(0.3)
        with self.assertRaises(grpc.RpcError) as caught:
            self.plan(request)
        self.assertEqual(caught.exception.code(), grpc.StatusCode.INVALID_ARGUMENT)
        self.assertIn('initial: 3 values given', caught.exception.details())
        request = self.request()
        request.options.hold_frames = 40
        with self.assertRaises(grpc.RpcError) as caught:
            self.plan(request)
        self.assertEqual(caught.exception.code(), grpc.StatusCode.INVALID_ARGUMENT)
        self.assertIn('options.hold_frames = 40; need 0..28', caught.exception.details())

    def control(self, requests):
        from glean.v1 import planner_pb2
        call = self.channel.stream_stream(
            '/glean.v1.Planner/Control',
            request_serializer=planner_pb2.ControlRequest.SerializeToString,
            response_deserializer=planner_pb2.ControlResponse.FromString)
        return call(requests, timeout=60)

    def control_start(self):
        from glean.v1 import planner_pb2
        return planner_pb2.ControlRequest(start=planner_pb2.ControlStart(
            model='branching', first_frame=[0.5, 0.05], goal=[0.2, 0.8],
            options=planner_pb2.PlanOptions(iterations=100, candidates=8, seed=5),
            step_iterations=10, step_candidates=2))

    def wait_sessions_closed(self):
        """Waits (at most 10 s) until glean_control_sessions is 0; returns the samples."""
        for _ in range(1000):
            samples = self.samples()
            if samples[('glean_control_sessions', ())] == 0:
                return samples
            time.sleep(0.01)
        self.fail('a control session stayed open')

    def test_control_session_observes_every_frame(self):
        import queue
        from glean.v1 import planner_pb2
        before = self.samples()
        steps = queue.Queue()

        def requests():
            # A perfect executor: each observed frame is the one the last step commanded.
            yield self.control_start()
            for frame in range(1, 30):
                step = steps.get(timeout=30)
                yield planner_pb2.ControlRequest(observation=planner_pb2.ControlObservation(
                    frame=frame, values=list(step.commands.values[:2])))
            steps.get(timeout=30)
            yield planner_pb2.ControlRequest(finish=planner_pb2.ControlFinish())

        kinds, replies = [], []
        for response in self.control(requests()):
            kinds.append(response.WhichOneof('response'))
            if response.HasField('step'):
                replies.append(response.step)
                steps.put(response.step)
        # The first plan's 100 iterations report every 10, before the first step; a reader
        # slower than the plan (a busy machine) gets some reports coalesced into the newest.
        first_step = kinds.index('step')
        self.assertEqual(kinds[0], 'accepted')
        self.assertEqual(set(kinds[1:first_step]), {'progress'})
        self.assertLessEqual(first_step - 1, 10)
        self.assertEqual([r.frame for r in replies], list(range(30)))
        self.assertEqual(replies[0].iterations, 100)
        self.assertTrue(all(r.iterations == 10 for r in replies[1:]))
        self.assertTrue(all(r.commands.steps == 1 for r in replies[:-1]))
        self.assertEqual(replies[-1].commands.steps, 0)
        self.assertEqual(list(replies[0].commands.names), ['x', 'y'])
        self.assertLess(replies[-1].goal_deviation, 0.01)
        self.assertTrue(all(r.step_time_s > 0 for r in replies))

        after = self.wait_sessions_closed()
        finished = ('glean_control_sessions_total', (('outcome', 'finished'),))
        self.assertEqual(after[finished] - before.get(finished, 0), 1)
        steps_count = ('glean_control_step_duration_seconds_count', ())
        self.assertEqual(after[steps_count] - before[steps_count], 29)
        lint = subprocess.run(['promtool', 'check', 'metrics'], input=self.scrape().encode(),
                              capture_output=True)
        self.assertEqual(lint.returncode, 0, lint.stdout.decode() + lint.stderr.decode())

    def test_control_bad_observation_names_the_field(self):
        import grpc
        from glean.v1 import planner_pb2
        bad = planner_pb2.ControlRequest(observation=planner_pb2.ControlObservation(
            frame=1, values=[0.5, float('nan')]))
        with self.assertRaises(grpc.RpcError) as caught:
            list(self.control(iter([self.control_start(), bad])))
        self.assertEqual(caught.exception.code(), grpc.StatusCode.INVALID_ARGUMENT)
        self.assertIn('observation.values[1] (y) = nan is not finite', caught.exception.details())
        with self.assertRaises(grpc.RpcError) as caught:
            list(self.control(iter([bad])))
        self.assertEqual(caught.exception.code(), grpc.StatusCode.FAILED_PRECONDITION)
        self.assertIn('the first message must be start', caught.exception.details())

    def test_control_session_of_a_killed_client_closes(self):
        before = self.samples()
        client = subprocess.Popen([sys.executable, '-c', KILLED_CLIENT, self.work,
                                   '127.0.0.1:%d' % self.grpc_port],
                                  stdout=subprocess.PIPE, stderr=subprocess.PIPE)
        try:
            line = client.stdout.readline().strip()
            if line != b'open':
                client.kill()
                self.fail('the client did not open a session: ' + client.stderr.read().decode())
            self.assertEqual(self.samples()[('glean_control_sessions', ())], 1)
        finally:
            client.kill()
            client.wait(timeout=30)
            client.stdout.close()
            client.stderr.close()
        after = self.wait_sessions_closed()
        cancelled = ('glean_control_sessions_total', (('outcome', 'cancelled'),))
        self.assertEqual(after[cancelled] - before.get(cancelled, 0), 1)

    def test_corrupt_version_counts_a_load_failure_and_keeps_serving(self):
        from glean.v1 import planner_pb2
        version_dir = os.path.join(self.work, 'repo', 'branching', '7')
        os.makedirs(version_dir)
        with open(os.path.join(version_dir, 'model.pb'), 'wb') as f:
            f.write(b'\x00garbage')
        before = self.samples()
        reload = self.unary('/glean.v1.PlannerAdmin/ReloadModels',
                            planner_pb2.ReloadModelsRequest(), planner_pb2.ReloadModelsResponse)
        shutil.rmtree(version_dir)
        after = self.samples()
        self.assertEqual(len(reload.failed), 1)
        self.assertTrue(reload.failed[0].startswith('branching/7: '), reload.failed[0])
        self.assertEqual(after[('glean_model_load_failures_total', ())] -
                         before[('glean_model_load_failures_total', ())], 1)
        self.assertEqual(after[('glean_models_loaded', ())], 1)
        info = self.unary('/glean.v1.Planner/GetModel', planner_pb2.GetModelRequest(name='branching'),
                          planner_pb2.ModelInfo)
        self.assertEqual(info.version, 1)

    def test_metrics_move_and_pass_promtool(self):
        import grpc
        before = self.samples()
        self.plan(self.request(iterations=30))
        bad = self.request()
        bad.options.iterations = 10 ** 9
        with self.assertRaises(grpc.RpcError):
            self.plan(bad)
        after = self.samples()

        def delta(name, **labels):
            key = (name, tuple(sorted(labels.items())))
            return after.get(key, 0) - before.get(key, 0)

        self.assertEqual(delta('glean_plans_total', model='branching', outcome='ok'), 1)
        self.assertEqual(delta('glean_plans_total', model='branching',
                               outcome='invalid_argument'), 1)
        self.assertEqual(delta('glean_plan_iterations_total', model='branching'), 30)
        self.assertEqual(delta('glean_plan_duration_seconds_count', model='branching'), 1)
        self.assertGreater(delta('glean_plan_duration_seconds_sum', model='branching'), 0)
        self.assertEqual(delta('glean_plan_queue_seconds_count'), 1)
        self.assertEqual(after[('glean_models_loaded', ())], 1)
        self.assertEqual(after[('glean_plans_in_flight', ())], 0)
        self.assertEqual(after[('glean_plan_queue_length', ())], 0)
        self.assertEqual(after[('glean_build_info', (('version', ARGS.version),))], 1)

        lint = subprocess.run(['promtool', 'check', 'metrics'], input=self.scrape().encode(),
                              capture_output=True)
        self.assertEqual(lint.returncode, 0, lint.stdout.decode() + lint.stderr.decode())


# Opens a Control session, says "open" once the first step arrived, and waits to be killed.
KILLED_CLIENT = """
import sys, time, grpc
sys.path.insert(0, sys.argv[1])
from glean.v1 import planner_pb2
channel = grpc.insecure_channel(sys.argv[2])
call = channel.stream_stream('/glean.v1.Planner/Control',
                             request_serializer=planner_pb2.ControlRequest.SerializeToString,
                             response_deserializer=planner_pb2.ControlResponse.FromString)
def requests():
    yield planner_pb2.ControlRequest(start=planner_pb2.ControlStart(
        model='branching', first_frame=[0.5, 0.05], goal=[0.2, 0.8],
        options=planner_pb2.PlanOptions(iterations=20, candidates=4)))
    time.sleep(120)
for response in call(requests(), timeout=120):
    if response.HasField('step'):
        print('open', flush=True)
"""


def main():
    global ARGS
    parser = argparse.ArgumentParser()
    parser.add_argument('--server', required=True)
    parser.add_argument('--model', required=True)
    parser.add_argument('--proto_dir', required=True)
    parser.add_argument('--version', required=True)
    ARGS, rest = parser.parse_known_args()
    unittest.main(argv=[sys.argv[0]] + rest, verbosity=2)


if __name__ == '__main__':
    main()
