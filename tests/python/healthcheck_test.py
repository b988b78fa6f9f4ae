#!/usr/bin/env python3
"""The images' HEALTHCHECK commands, taken from docker/Dockerfile as they stand, run against the
real glean-server and glean-sim on 127.0.0.1 (with the daemon's port in place of the image's):
SERVING (exit 0) while serving, and a failed check once SIGTERM has arrived (NOT_SERVING while
the daemon drains, nothing listening once it has stopped).

    healthcheck_test.py --bin_dir DIR --dockerfile FILE --model_repository DIR
"""

import argparse
import os
import signal
import subprocess
import sys
import tempfile
import time
import unittest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..'))
import docker_rules  # noqa: E402

ARGS = None


def healthcheck(stage):
    """The words of a daemon stage's HEALTHCHECK CMD."""
    stages = docker_rules.dockerfile_stages(open(ARGS.dockerfile).read())
    checks = [a for i, a in docker_rules.chain(stages, stage) if i == 'HEALTHCHECK']
    words = checks[-1].split('CMD', 1)[1]
    return docker_rules.exec_form(words)


def start(argv, work):
    """The daemon started with port 0 and a port file: (process, grpc port)."""
    port_file = os.path.join(work, 'ports')
    with open(os.path.join(work, 'daemon.log'), 'w') as log:
        process = subprocess.Popen(argv + ['--host=127.0.0.1', '--port=0',
                                           '--metrics_address=127.0.0.1:0',
                                           '--port_file=' + port_file], stderr=log)
    for _ in range(3000):
        if os.path.exists(port_file):
            ports = dict(line.split('=') for line in open(port_file).read().split())
            return process, int(ports['grpc_port'])
        if process.poll() is not None:
            raise AssertionError(open(os.path.join(work, 'daemon.log')).read())
        time.sleep(0.01)
    raise AssertionError('the daemon wrote no port file')


def run_check(words, image_port, port):
    """The HEALTHCHECK command with the built glean and the daemon's port: (exit code, output)."""
    argv = [os.path.join(ARGS.bin_dir, words[0])] + [
        w.replace(':%s' % image_port, ':%d' % port) for w in words[1:]]
    done = subprocess.run(argv, capture_output=True, text=True, timeout=30)
    return done.returncode, done.stdout + done.stderr


class HealthcheckTest(unittest.TestCase):

    def check_daemon(self, stage, argv):
        words = healthcheck(stage)
        image_port = docker_rules.DAEMONS[stage][0]
        self.assertIn('127.0.0.1:' + image_port, words)
        with tempfile.TemporaryDirectory() as work:
            process, port = start(argv, work)
            try:
                code, output = run_check(words, image_port, port)
                self.assertEqual(code, 0, output)
                self.assertIn('SERVING', output)
                process.send_signal(signal.SIGTERM)
                code, output = run_check(words, image_port, port)
                self.assertNotEqual(code, 0, output)
            finally:
                process.kill()
                process.wait(timeout=30)

    def test_glean_server(self):
        self.check_daemon('glean-server', [
            os.path.join(ARGS.bin_dir, 'glean-server'),
            '--model_repository=' + ARGS.model_repository, '--poll_interval=0',
            '--drain_timeout=30s'])

    def test_glean_sim(self):
        self.check_daemon('glean-sim', [os.path.join(ARGS.bin_dir, 'glean-sim'), 'serve',
                                        '--drain_timeout=30s'])


def main():
    global ARGS
    parser = argparse.ArgumentParser()
    parser.add_argument('--bin_dir', required=True)
    parser.add_argument('--dockerfile', required=True)
    parser.add_argument('--model_repository', required=True)
    ARGS, rest = parser.parse_known_args()
    unittest.main(argv=[sys.argv[0]] + rest, verbosity=2)


if __name__ == '__main__':
    main()
