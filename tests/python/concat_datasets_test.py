#!/usr/bin/env python3
"""scripts/concat_datasets.py on small datasets made here: the sequences in order and
renumbered, the values unchanged to the character, the scenes renumbered, the first input's
test files copied, the command recorded, and inputs that do not fit refused without output."""

import argparse
import csv
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

SCRIPT = None


def write_dataset(directory, sequences, scene_seeds, scene_header=("index", "task_block", "scene_seed")):
    """sequences: a list of [frames][dims] string values; one scene row each."""
    os.makedirs(directory)
    dims = len(sequences[0][0])
    with open(os.path.join(directory, "train.csv"), "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(["t"] + [f"s{k}_d{d}" for k in range(len(sequences)) for d in range(dims)])
        for t in range(len(sequences[0])):
            w.writerow([t] + [v for seq in sequences for v in seq[t]])
    with open(os.path.join(directory, "train_scenes.csv"), "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(scene_header)
        for i, seed in enumerate(scene_seeds):
            w.writerow([i, i % 2, seed][: len(scene_header)])
    for name in ("test.csv", "test_scenes.csv"):
        with open(os.path.join(directory, name), "w") as f:
            f.write(f"{os.path.basename(directory)} {name}\n")


def run(*args):
    return subprocess.run([sys.executable, SCRIPT, *args], capture_output=True, text=True)


class ConcatDatasetsTest(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.mkdtemp(prefix="concat_datasets_")
        # Values as a generator writes them, with digits a float round trip would change.
        self.a = [[["0.10000000000000001", "2"], ["0.3", "4"]], [["5", "6.0"], ["7", "8"]]]
        self.b = [[["-1.2345678901234567", "1e-300"], ["9", "10"]]]
        write_dataset(os.path.join(self.dir, "a"), self.a, [11, 12])
        write_dataset(os.path.join(self.dir, "b"), self.b, [13])

    def tearDown(self):
        shutil.rmtree(self.dir, ignore_errors=True)

    def read(self, name, out="out"):
        with open(os.path.join(self.dir, out, name), newline="") as f:
            return list(csv.reader(f))

    def test_sequences_follow_in_order_with_their_values_and_scenes(self):
        out = os.path.join(self.dir, "out")
        result = run("--out", out, os.path.join(self.dir, "a"), os.path.join(self.dir, "b"))
        self.assertEqual(result.returncode, 0, result.stderr)
        self.assertIn("3 sequences of 2 frames x 2 dims", result.stdout)
        rows = self.read("train.csv")
        self.assertEqual(rows[0], ["t", "s0_d0", "s0_d1", "s1_d0", "s1_d1", "s2_d0", "s2_d1"])
        expected = self.a + self.b
        for t in range(2):
            self.assertEqual(rows[t + 1], [str(t)] + [v for seq in expected for v in seq[t]])
        scenes = self.read("train_scenes.csv")
        self.assertEqual([r[0] for r in scenes[1:]], ["0", "1", "2"])
        self.assertEqual([r[2] for r in scenes[1:]], ["11", "12", "13"])
        for name in ("test.csv", "test_scenes.csv"):
            with open(os.path.join(out, name)) as f:
                self.assertEqual(f.read(), f"a {name}\n")
        with open(os.path.join(out, "generation.txt")) as f:
            self.assertIn("concat_datasets.py --out DIR", f.read())

    def test_a_second_run_gives_the_same_bytes(self):
        inputs = [os.path.join(self.dir, "a"), os.path.join(self.dir, "b")]
        self.assertEqual(run("--out", os.path.join(self.dir, "one"), *inputs).returncode, 0)
        self.assertEqual(run("--out", os.path.join(self.dir, "two"), *inputs).returncode, 0)
        for name in ("train.csv", "train_scenes.csv"):
            with open(os.path.join(self.dir, "one", name), "rb") as f1, open(
                os.path.join(self.dir, "two", name), "rb"
            ) as f2:
                self.assertEqual(f1.read(), f2.read(), name)

    def test_a_rerun_replaces_the_output_whole(self):
        out = os.path.join(self.dir, "out")
        inputs = [os.path.join(self.dir, "a"), os.path.join(self.dir, "b")]
        self.assertEqual(run("--out", out, *inputs).returncode, 0)
        with open(os.path.join(out, "stale.txt"), "w") as f:
            f.write("from before\n")
        self.assertEqual(run("--out", out, inputs[1], inputs[0]).returncode, 0)
        self.assertFalse(os.path.exists(os.path.join(out, "stale.txt")))
        self.assertEqual([r[2] for r in self.read("train_scenes.csv")[1:]], ["13", "11", "12"])
        self.assertEqual([n for n in os.listdir(self.dir) if n.startswith(".concat")], [])

    def test_inputs_that_do_not_fit_are_refused_and_nothing_is_written(self):
        write_dataset(os.path.join(self.dir, "short"), [[["1", "2"]]], [14])
        write_dataset(os.path.join(self.dir, "other_scenes"), self.b, [15], ("index", "scene_seed"))
        cases = {
            "short": "time steps differ",
            "other_scenes": "columns differ",
        }
        for name, words in cases.items():
            out = os.path.join(self.dir, "out_" + name)
            result = run("--out", out, os.path.join(self.dir, "a"), os.path.join(self.dir, name))
            self.assertNotEqual(result.returncode, 0, name)
            self.assertIn(words, result.stderr, name)
            self.assertFalse(os.path.exists(out), name)
        self.assertEqual([n for n in os.listdir(self.dir) if n.startswith(".concat")], [])


if __name__ == "__main__":
    parser = argparse.ArgumentParser()
    parser.add_argument("--script", required=True)
    args, rest = parser.parse_known_args()
    SCRIPT = args.script
    unittest.main(argv=[sys.argv[0]] + rest)
