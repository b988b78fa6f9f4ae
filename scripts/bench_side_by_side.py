#!/usr/bin/env python3
"""Runs two glean-bench binaries side by side and prints their medians as a Markdown table.

    python3 scripts/bench_side_by_side.py OLD/glean-bench NEW/glean-bench [--filter REGEX]
        [--repetitions 3] [--rounds 1] [--json OUT.json]

Benchmark by benchmark (those both binaries list and the filter matches), the old binary runs its
repetitions, then the new one, so that both meet the machine in the same state; --rounds repeats
the whole series. Each row is the median wall time of each binary's repetitions over all rounds,
with the ratio new / old and the spread of the old binary's repetitions, which is the noise a
ratio must leave to mean anything. Standard library only.
"""

import argparse
import json
import os
import re
import statistics
import subprocess
import sys
import tempfile


def listed(binary):
    out = subprocess.run([binary, "--benchmark_list_tests=true"], capture_output=True, text=True)
    if out.returncode != 0:
        sys.exit(f"bench_side_by_side: {binary} --benchmark_list_tests failed: {out.stderr.strip()}")
    return [line.strip() for line in out.stdout.splitlines() if line.strip()]


def times(binary, name, repetitions):
    """The wall times (the binary's time unit) of `repetitions` runs of benchmark `name`."""
    with tempfile.NamedTemporaryFile(suffix=".json") as f:
        out = subprocess.run(
            [binary, f"--benchmark_filter=^{re.escape(name)}$",
             f"--benchmark_repetitions={repetitions}", f"--benchmark_out={f.name}",
             "--benchmark_out_format=json"], capture_output=True, text=True)
        if out.returncode != 0:
            sys.exit(f"bench_side_by_side: {binary} {name} failed: {out.stderr.strip()}")
        report = json.load(open(f.name))
    runs = [b for b in report["benchmarks"] if b.get("run_type", "iteration") == "iteration"]
    if not runs:
        sys.exit(f"bench_side_by_side: {binary} ran no repetition of {name}")
    return [b["real_time"] for b in runs], runs[0]["time_unit"]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("old")
    parser.add_argument("new")
    parser.add_argument("--filter", default=".", help="benchmarks whose name this matches")
    parser.add_argument("--repetitions", type=int, default=3)
    parser.add_argument("--rounds", type=int, default=1)
    parser.add_argument("--json", help="also write every time here")
    args = parser.parse_args()
    for flag in ("repetitions", "rounds"):
        if getattr(args, flag) < 1:
            sys.exit(f"bench_side_by_side: --{flag} = {getattr(args, flag)} must be at least 1")
    for binary in (args.old, args.new):
        if not os.access(binary, os.X_OK):
            sys.exit(f"bench_side_by_side: {binary!r} is not an executable")
    try:
        pattern = re.compile(args.filter)
    except re.error as e:
        sys.exit(f"bench_side_by_side: --filter {args.filter!r} is not a regular expression: {e}")
    old_names = set(listed(args.old))
    names = [n for n in listed(args.new) if n in old_names and pattern.search(n)]
    if not names:
        sys.exit(f"bench_side_by_side: no benchmark both binaries list matches {args.filter!r}")

    results = {n: {"old": [], "new": [], "unit": ""} for n in names}
    total = len(names) * args.rounds
    for r in range(args.rounds):
        for i, name in enumerate(names):
            for which in ("old", "new"):
                t, unit = times(getattr(args, which), name, args.repetitions)
                results[name][which] += t
                results[name]["unit"] = unit
            print(f"bench_side_by_side: {r * len(names) + i + 1}/{total} {name}", file=sys.stderr)

    print(f"| benchmark | old | new | new / old | old's repetitions |")
    print(f"|---|---|---|---|---|")
    for name in names:
        old, new, unit = results[name]["old"], results[name]["new"], results[name]["unit"]
        mo, mn = statistics.median(old), statistics.median(new)
        print(f"| `{name}` ({unit}) | {mo:.1f} | {mn:.1f} | {mn / mo:.2f} | "
              f"{min(old):.1f}-{max(old):.1f} |")
    if args.json:
        tmp = args.json + ".tmp"
        with open(tmp, "w") as f:
            json.dump({"old": args.old, "new": args.new, "repetitions": args.repetitions,
                       "rounds": args.rounds, "results": results}, f, indent=1)
        os.replace(tmp, args.json)


if __name__ == "__main__":
    main()
