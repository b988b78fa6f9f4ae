#!/usr/bin/env python3
"""scripts/pvrnn_statement.py, the independent numpy statement of the reference PV-RNN, checked on
its own: the golden numbers of docs/numerics.md sec. 9, its gradients against central finite
differences, a resumed training equal to an uninterrupted one, and a model file glean plans with."""

import argparse
import importlib.util
import os
import subprocess
import sys
import tempfile
import unittest

import numpy as np

ARGS = None


def load_statement():
    spec = importlib.util.spec_from_file_location("pvrnn_statement", ARGS.statement)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


class StatementTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.st = load_statement()
        cls.pb = cls.st.model_pb2()

    def run_statement(self, *args):
        return subprocess.run([sys.executable, ARGS.statement, *args], check=True,
                              capture_output=True, text=True).stdout

    def test_golden_numbers(self):
        # docs/numerics.md sec. 9; the gradients there are finite differences (h = 1e-6).
        expected = {"test-form total": [15.5676148], "dA[0,1,0,0]": [0.01155372],
                    "dA[5,1,1,2]": [-0.009171472], "dA[29,2,2,1]": [0.007153388],
                    "dWout[3,7]": [-0.0293519], "dbh1[4]": [0.8459498],
                    "x[seq0][t=0][:3]": [0.0916092517, 0.0958353473, 0.101956896]}
        out = self.run_statement("golden", "--data", ARGS.train_data)
        got = {}
        for line in out.splitlines():
            key, _, values = line.partition(": ")
            got[key] = [float(v) for v in values.split()]
        for key, want in expected.items():
            self.assertIn(key, got, out)
            np.testing.assert_allclose(got[key], want, rtol=2e-6, err_msg=key)

    def small_network(self):
        arch = self.pb.Architecture()
        for n, z, tau, w in [(5, 2, 2, 0.3), (4, 1, 4, 0.2)]:
            arch.layers.add(neurons=n, z_units=z, tau=tau, meta_prior=w)
        arch.w_init, arch.timesteps = 0.05, 6
        for name in "xy":
            arch.dims.add(name=name, min=0, max=1, sigma=0.05, bins=10)
        return self.st.Network(arch)

    def test_gradients_match_finite_differences(self):
        net = self.small_network()
        rng = np.random.default_rng(7)
        P = {name: rng.normal(0, 0.6, shape) for name, shape in net.shapes}
        T, B = net.T, 3
        A = [rng.normal(0, 0.5, (T, B, 2 * z)) for z in net.Z]
        eps = [rng.standard_normal((T, B, z)) for z in net.Z]
        target = np.stack([net.encode(rng.uniform(0, 1, (T, 2))) for _ in range(B)], 1)
        fw = rng.integers(0, 2, (T, B)) * 0.1
        _, _, (G, GA) = net.run(P, A, eps, target, fw)

        def loss():
            return net.run(P, A, eps, target, fw, grad=False)[0].sum()

        def check(array, grad, idx, label):
            h = 1e-6
            array[idx] += h
            up = loss()
            array[idx] -= 2 * h
            down = loss()
            array[idx] += h
            fd = (up - down) / (2 * h)
            self.assertAlmostEqual(grad[idx], fd, delta=1e-6 + 1e-5 * abs(fd), msg=label)

        for name, shape in net.shapes:
            for _ in range(2):
                idx = tuple(rng.integers(0, s) for s in shape)
                check(P[name], G[name], idx, f"{name}{idx}")
        for l in range(net.L):
            for _ in range(6):
                idx = tuple(rng.integers(0, s) for s in A[l].shape)
                check(A[l], GA[l], idx, f"A{l + 1}{idx}")

    def test_resumed_training_equals_an_uninterrupted_one_and_glean_plans_with_it(self):
        with tempfile.TemporaryDirectory() as d:
            common = ["train", "--template", ARGS.template, "--data", ARGS.train_data,
                      "--seed", "3", "--checkpoint_interval", "4", "--name", "statement"]
            whole, parts = os.path.join(d, "whole.pb"), os.path.join(d, "parts.pb")
            self.run_statement(*common, "--epochs", "8", "--out", whole)
            self.run_statement(*common, "--epochs", "4", "--out", parts)
            resumed = self.run_statement(*common, "--epochs", "8", "--out", parts)
            self.assertIn("resumed at epoch 4", resumed)
            with open(whole, "rb") as a, open(parts, "rb") as b:
                self.assertEqual(a.read(), b.read())
            other_seed = [*common, "--epochs", "8", "--out", whole]
            other_seed[other_seed.index("--seed") + 1] = "4"
            refused = subprocess.run([sys.executable, ARGS.statement, *other_seed],
                                     capture_output=True, text=True)
            self.assertNotEqual(refused.returncode, 0)
            self.assertIn("--seed = 3", refused.stderr)
            test_csv = os.path.join(ARGS.test_dir, "path_2g_test_0_softmax10.csv")
            out = subprocess.run([ARGS.glean, "plan", "--model", whole, "--init", test_csv,
                                  "--goal", test_csv, "--iterations", "3",
                                  "--out", os.path.join(d, "plan.csv")],
                                 capture_output=True, text=True)
            self.assertEqual(out.returncode, 0, out.stderr)
            self.assertIn("plan with statement", out.stderr + out.stdout)


if __name__ == "__main__":
    parser = argparse.ArgumentParser()
    parser.add_argument("--statement", required=True)
    parser.add_argument("--glean", required=True)
    parser.add_argument("--template", required=True)
    parser.add_argument("--train_data", required=True)
    parser.add_argument("--test_dir", required=True)
    ARGS, rest = parser.parse_known_args()
    unittest.main(argv=[sys.argv[0]] + rest)
