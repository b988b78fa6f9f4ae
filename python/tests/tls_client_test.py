#!/usr/bin/env python3
"""glean_client's TLS and token parameters against a real glean-server serving TLS with bearer
tokens (--tls_cert, --tls_key, --auth_token_file): a certificate made here with openssl for
127.0.0.1, a token file, and the calls that must pass and fail."""

import os
import shutil
import subprocess
import sys
import tempfile
import unittest

import daemons

HERE = os.path.dirname(os.path.abspath(__file__))
ARGS = None
TOKEN = 'glean-test-token-5d1f'


def make_certificate(work, name):
    """A self-signed certificate for 127.0.0.1 and localhost: (cert path, key path)."""
    cert, key = os.path.join(work, name + '.crt'), os.path.join(work, name + '.key')
    subprocess.run(['openssl', 'req', '-x509', '-newkey', 'rsa:2048', '-nodes', '-days', '2',
                    '-subj', '/CN=localhost',
                    '-addext', 'subjectAltName=IP:127.0.0.1,DNS:localhost',
                    '-keyout', key, '-out', cert], check=True, stdout=subprocess.DEVNULL,
                   stderr=subprocess.DEVNULL)
    return cert, key


class TlsClientTest(unittest.TestCase):

    @classmethod
    def setUpClass(cls):
        cls.work = tempfile.mkdtemp(prefix='glean_tls_client_test_')
        subprocess.run([sys.executable, os.path.join(HERE, '..', 'generate_stubs.py'),
                        '--proto_dir', ARGS.proto_dir, '--out', cls.work], check=True,
                       stdout=subprocess.DEVNULL)
        sys.path[:0] = [cls.work, os.path.join(HERE, '..')]
        cls.cert, key = make_certificate(cls.work, 'server')
        cls.other_ca, _ = make_certificate(cls.work, 'other')
        tokens = os.path.join(cls.work, 'tokens')
        with open(tokens, 'w') as f:
            f.write(TOKEN + '\n')
        cls.server = daemons.planner(ARGS.server, {'branching': ARGS.model}, extra_flags=[
            '--tls_cert=' + cls.cert, '--tls_key=' + key, '--auth_token_file=' + tokens])

    @classmethod
    def tearDownClass(cls):
        cls.server.stop()
        shutil.rmtree(cls.work, ignore_errors=True)

    def test_tls_with_the_token_plans(self):
        from glean_client import Planner
        with Planner(self.server.grpc_target, ca_file=self.cert, token=TOKEN) as planner:
            self.assertEqual([m.name for m in planner.list_models()], ['branching'])
            result = planner.plan('branching', [0.5, 0.05], [0.2, 0.8], iterations=20,
                                  candidates=4, seed=3)
            self.assertEqual(result.iterations, 20)

    def test_a_missing_or_wrong_token_is_unauthenticated(self):
        from glean_client import GleanError, Planner
        for token in (None, 'not-the-token'):
            with Planner(self.server.grpc_target, ca_file=self.cert, token=token) as planner:
                with self.assertRaises(GleanError) as caught:
                    planner.list_models()
                self.assertEqual(caught.exception.code, 'UNAUTHENTICATED', token)

    def test_plaintext_and_an_unknown_ca_do_not_connect(self):
        from glean_client import GleanError, Planner
        for ca_file in (None, self.other_ca):
            with Planner(self.server.grpc_target, ca_file=ca_file, token=TOKEN,
                         timeout_s=10) as planner:
                with self.assertRaises(GleanError) as caught:
                    planner.list_models()
                self.assertEqual(caught.exception.code, 'UNAVAILABLE', ca_file)


if __name__ == '__main__':
    daemons.run_tests(globals(), '--proto_dir')
