#!/usr/bin/env python3
"""Success and error at the goal per model and mode from one or more runs.tsv files.

usage: scripts/summarize_runs.py DIR_OR_RUNS_TSV... : one line per (file, model, mode): episodes,
success (%), error at goal over successes (mean +- sem, cm), the lowest per-test success count,
and the failure kinds counted.
"""
import collections
import math
import os
import sys


def rows(path):
    with open(path) as f:
        header = f.readline().rstrip("\n").split("\t")
        for line in f:
            fields = line.rstrip("\n").split("\t")
            if len(fields) == len(header):
                yield dict(zip(header, fields))


def main(paths):
    for p in paths:
        tsv = os.path.join(p, "runs.tsv") if os.path.isdir(p) else p
        groups = collections.defaultdict(list)
        for r in rows(tsv):
            groups[(r["model"], r.get("mode", "open"))].append(r)
        for (model, mode), rs in sorted(groups.items()):
            ok = [r for r in rs if r["success"] == "1"]
            err = [float(r["placement_error_cm"]) for r in ok]
            mean = sum(err) / len(err) if err else float("nan")
            sem = (math.sqrt(sum((e - mean) ** 2 for e in err) / (len(err) - 1) / len(err))
                   if len(err) > 1 else float("nan"))
            per_test = collections.Counter(r["test"] for r in ok)
            tests = sorted({r["test"] for r in rs}, key=int)
            worst = min(per_test.get(t, 0) for t in tests)
            runs_per_test = len(rs) / len(tests)
            kinds = collections.Counter(k for r in rs for k in r["failures"].split(",") if k != "-")
            print(f"{os.path.basename(os.path.dirname(tsv)) or tsv}\t{model}\t{mode}\t{len(rs)}\t"
                  f"{100 * len(ok) / len(rs):.1f} %\t{mean:.2f} +- {sem:.2f} cm\t"
                  f"worst test {worst}/{runs_per_test:g}\t{dict(kinds)}")


if __name__ == "__main__":
    main(sys.argv[1:])
