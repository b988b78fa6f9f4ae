#!/usr/bin/env python3
"""glean-sim serve's interfaces checked with outside tools: a Python grpcio client (messages from
protoc --python_out), gRPC health and reflection, and the Prometheus exposition parsed by
prometheus_client's parser and linted by promtool."""

import argparse
import csv
import os
import queue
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
        cls.target = '127.0.0.1:' + ports['grpc_port']
        cls.channel = grpc.insecure_channel(cls.target)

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

    @staticmethod
    def first_demonstration():
        """The scene and plan of the first shipped test demonstration."""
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
        return scene, plan

    def open_episode(self):
        """A RunEpisode stream in lock step: returns (send, responses)."""
        from glean.v1 import simulator_pb2
        requests = queue.Queue()
        call = self.channel.stream_stream(
            '/glean.v1.Simulator/RunEpisode',
            request_serializer=simulator_pb2.EpisodeRequest.SerializeToString,
            response_deserializer=simulator_pb2.EpisodeResponse.FromString)
        responses = call(iter(requests.get, None), timeout=60)
        return requests.put, responses

    def test_stepped_episode_matches_execute_plan(self):
        from glean.v1 import simulator_pb2
        scene, plan = self.first_demonstration()
        whole = self.unary('/glean.v1.Simulator/ExecutePlan',
                           simulator_pb2.ExecutePlanRequest(scene=scene, plan=plan,
                                                            record_frames=True),
                           simulator_pb2.EpisodeReport)
        before, _ = self.samples()
        send, responses = self.open_episode()
        send(simulator_pb2.EpisodeRequest(start=simulator_pb2.EpisodeStart(
            scene=scene, first_command=plan.values[0:8], record_frames=True)))
        frame = next(responses).frame
        self.assertEqual(frame.frame, 0)
        self.assertEqual(list(frame.values), list(whole.frames.values[0:17]))
        for k in range(1, plan.steps):
            send(simulator_pb2.EpisodeRequest(step=simulator_pb2.EpisodeStep(
                frame=k, command=plan.values[17 * k:17 * k + 8])))
            frame = next(responses).frame
            self.assertEqual(frame.frame, k)
            self.assertEqual(list(frame.values), list(whole.frames.values[17 * k:17 * k + 17]))
        send(simulator_pb2.EpisodeRequest(finish=simulator_pb2.EpisodeFinish()))
        report = next(responses).report
        send(None)  # half-close
        self.assertEqual(list(responses), [])
        whole.wall_time_s = report.wall_time_s = 0
        self.assertEqual(report, whole)  # every field, bit for bit
        after, _ = self.samples()
        self.assertEqual(after[('glean_sim_episodes', ())], 0)
        self.assertEqual(after[('glean_sim_step_duration_seconds_count', ())] -
                         before.get(('glean_sim_step_duration_seconds_count', ()), 0), 79)
        key = ('glean_sim_stepped_episodes_total', (('outcome', 'success'),))
        self.assertEqual(after[key] - before.get(key, 0), 1)

    def test_stepped_episode_refuses_a_step_after_finish(self):
        import grpc
        from glean.v1 import simulator_pb2
        scene, plan = self.first_demonstration()
        send, responses = self.open_episode()
        send(simulator_pb2.EpisodeRequest(start=simulator_pb2.EpisodeStart(scene=scene)))
        self.assertEqual(next(responses).frame.frame, 0)
        send(simulator_pb2.EpisodeRequest(finish=simulator_pb2.EpisodeFinish()))
        self.assertTrue(next(responses).HasField('report'))
        send(simulator_pb2.EpisodeRequest(step=simulator_pb2.EpisodeStep(
            frame=1, command=plan.values[17:25])))
        with self.assertRaises(grpc.RpcError) as caught:
            next(responses)
        self.assertEqual(caught.exception.code(), grpc.StatusCode.INVALID_ARGUMENT)
        self.assertIn('a step after finish', caught.exception.details())
        send(None)

    def test_a_killed_client_process_frees_its_episode(self):
        script = '\n'.join([
            'import sys, time, grpc',
            'sys.path.insert(0, %r)' % self.work,
            'from glean.v1 import simulator_pb2 as s',
            'ch = grpc.insecure_channel(%r)' % self.target,
            'call = ch.stream_stream("/glean.v1.Simulator/RunEpisode",',
            '    request_serializer=s.EpisodeRequest.SerializeToString,',
            '    response_deserializer=s.EpisodeResponse.FromString)',
            'def requests():',
            '    yield s.EpisodeRequest(start=s.EpisodeStart(scene=s.Scene.FromString(%r)))'
            % self.first_demonstration()[0].SerializeToString(),
            '    time.sleep(600)',
            'responses = call(requests(), timeout=600)',
            'next(responses)',
            'print("open", flush=True)',
            'time.sleep(600)'])
        child = subprocess.Popen([sys.executable, '-c', script], stdout=subprocess.PIPE)
        try:
            self.assertEqual(child.stdout.readline().strip(), b'open')
            self.assertEqual(self.samples()[0][('glean_sim_episodes', ())], 1)
        finally:
            child.kill()
            child.wait(timeout=30)
            child.stdout.close()
        for _ in range(500):
            if self.samples()[0][('glean_sim_episodes', ())] == 0:
                break
            time.sleep(0.02)
        self.assertEqual(self.samples()[0][('glean_sim_episodes', ())], 0)

    def test_execute_a_demonstration_and_watch_the_metrics(self):
        from glean.v1 import simulator_pb2
        scene, plan = self.first_demonstration()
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
