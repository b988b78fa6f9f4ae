#!/usr/bin/env python3
"""scripts/bench_side_by_side.py with the real glean-bench as both binaries, on its cheapest
benchmark: one row per benchmark both list, a ratio from the two medians, the JSON record of every
time, and bad arguments refused with their names and values, writing nothing."""

import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
import unittest

SCRIPT = None
BENCH = None
CHEAP = "BM_DynamicArmChainStep"


def run(*args):
    return subprocess.run([sys.executable, SCRIPT, *args], capture_output=True, text=True)


class BenchSideBySideTest(unittest.TestCase):
    def test_a_row_per_benchmark_with_the_ratio_of_the_medians(self):
        with tempfile.TemporaryDirectory() as d:
            out = os.path.join(d, "times.json")
            result = run(BENCH, BENCH, "--filter", CHEAP, "--repetitions", "2", "--json", out)
            self.assertEqual(result.returncode, 0, result.stderr)
            rows = [l for l in result.stdout.splitlines() if l.startswith(f"| `{CHEAP}")]
            self.assertEqual(len(rows), 1, result.stdout)
            cells = [c.strip() for c in rows[0].strip("|").split("|")]
            old, new, ratio = float(cells[1]), float(cells[2]), float(cells[3])
            self.assertGreater(old, 0)
            self.assertAlmostEqual(ratio, round(new / old, 2), places=2)
            record = json.load(open(out))
            times = record["results"][f"{CHEAP}/real_time"]
            self.assertEqual(len(times["old"]), 2)
            self.assertEqual(len(times["new"]), 2)
            self.assertTrue(re.match(r"^\d+\.\d-\d+\.\d$", cells[4]), cells[4])
            self.assertIn("1/1", result.stderr)  # progress

    def test_bad_arguments_are_named(self):
        with tempfile.TemporaryDirectory() as d:
            out = os.path.join(d, "times.json")
            cases = [
                (["--repetitions", "0"], "--repetitions = 0"),
                (["--filter", "("], "--filter '('"),
                (["--filter", "NoSuchBenchmark"], "'NoSuchBenchmark'"),
            ]
            for extra, words in cases:
                result = run(BENCH, BENCH, "--json", out, *extra)
                self.assertNotEqual(result.returncode, 0, extra)
                self.assertIn(words, result.stderr, extra)
            result = run(os.path.join(d, "missing"), BENCH)
            self.assertNotEqual(result.returncode, 0)
            self.assertIn("missing' is not an executable", result.stderr)
            self.assertFalse(os.path.exists(out))


if __name__ == "__main__":
    parser = argparse.ArgumentParser()
    parser.add_argument("--script", required=True)
    parser.add_argument("--bench", required=True)
    known, rest = parser.parse_known_args()
    SCRIPT, BENCH = known.script, known.bench
    unittest.main(argv=[sys.argv[0]] + rest)
