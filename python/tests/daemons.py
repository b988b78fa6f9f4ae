"""glean-server and glean-sim started on 127.0.0.1 with free ports, for the Python tests."""

import os
import shutil
import signal
import subprocess
import tempfile
import sys
import time


class Daemon:
    """One daemon process on loopback, owned by the test that starts it; not thread-safe.

    grpc_target and metrics_url are known once start() returns. stop() sends SIGTERM and waits.
    """

    def __init__(self, argv, name):
        self.argv = argv
        self.name = name
        self.work = tempfile.mkdtemp(prefix=name + '_')
        self.process = None
        self.log_path = os.path.join(self.work, name + '.log')

    def start(self, startup_s=30.0):
        port_file = os.path.join(self.work, 'ports.txt')
        self._log = open(self.log_path, 'w')
        self.process = subprocess.Popen(
            self.argv + ['--host=127.0.0.1', '--port=0', '--metrics_address=127.0.0.1:0',
                         '--port_file=' + port_file], stderr=self._log)
        ports = {}
        # Bounded: startup_s in 10 ms polls.
        for _ in range(int(startup_s * 100)):
            if os.path.exists(port_file):
                with open(port_file) as f:
                    ports = dict(line.split('=') for line in f.read().split())
                if 'metrics_port' in ports:
                    break
            if self.process.poll() is not None:
                break
            time.sleep(0.01)
        if 'grpc_port' not in ports or 'metrics_port' not in ports:
            log = self.log()
            self.stop()
            raise RuntimeError('%s did not start; its log:\n%s' % (self.name, log))
        self.grpc_target = '127.0.0.1:' + ports['grpc_port']
        self.metrics_url = 'http://127.0.0.1:%s/metrics' % ports['metrics_port']
        return self

    def log(self):
        with open(self.log_path) as f:
            return f.read()

    def stop(self):
        if self.process is not None and self.process.poll() is None:
            self.process.send_signal(signal.SIGTERM)
            self.process.wait(timeout=60)
        if getattr(self, '_log', None):
            self._log.close()
        shutil.rmtree(self.work, ignore_errors=True)


def planner(server_binary, model_files, extra_flags=()):
    """A glean-server serving model_files ({name: path to model.pb}) as version 1 each, with
    extra_flags."""
    daemon = Daemon([server_binary], 'glean-server')
    repo = os.path.join(daemon.work, 'repo')
    for name, path in model_files.items():
        os.makedirs(os.path.join(repo, name, '1'))
        shutil.copy(path, os.path.join(repo, name, '1', 'model.pb'))
    daemon.argv += ['--model_repository=' + repo, '--poll_interval=0'] + list(extra_flags)
    return daemon.start()


def simulator(sim_binary):
    """A glean-sim serve."""
    return Daemon([sim_binary, 'serve'], 'glean-sim').start()


def arm_demonstration(data_dir, index=0):
    """The scene (as glean_client.Scene arguments) and the 17-dim rows of a shipped test
    demonstration of data/arm."""
    import csv
    with open(os.path.join(data_dir, 'test.csv')) as f:
        rows = list(csv.reader(f))[1:]
    # test.csv: a row per frame, the frame index then 17 columns per sequence, side by side.
    first = 1 + 17 * index
    frames = [[float(v) for v in row[first:first + 17]] for row in rows]
    with open(os.path.join(data_dir, 'test_scenes.csv')) as f:
        scene = list(csv.DictReader(f))[index]
    blocks = [(float(scene['block%d_x_cm' % b]), float(scene['block%d_y_cm' % b])) for b in (0, 1)]
    discs = [(float(scene['disc%d_x_cm' % d]), float(scene['disc%d_y_cm' % d])) for d in (0, 1)]
    return blocks, discs, (int(scene['task_block']), int(scene['task_disc'])), frames


def test_arguments(*extra_required):
    """The daemon tests' command line: the binaries, a 2D model, data/arm and extra_required
    flags; returns (namespace, the arguments left for unittest)."""
    import argparse
    parser = argparse.ArgumentParser()
    parser.add_argument('--server', required=True, help='glean-server')
    parser.add_argument('--sim', required=True, help='glean-sim')
    parser.add_argument('--model', required=True, help='a 2D model.pb (branching)')
    parser.add_argument('--data', required=True, help='data/arm')
    for flag in extra_required:
        parser.add_argument(flag, required=True)
    return parser.parse_known_args()


def run_tests(module_globals, *extra_required):
    """A daemon test's main: parses the command line into the module's ARGS and runs its
    unittest cases."""
    import unittest
    args, rest = test_arguments(*extra_required)
    module_globals['ARGS'] = args
    unittest.main(argv=[sys.argv[0]] + rest, verbosity=2)
