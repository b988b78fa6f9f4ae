#!/usr/bin/env python3
"""Concatenates the training demonstrations of arm datasets into one dataset directory.

    python3 scripts/concat_datasets.py --out data/arm_refwide data/arm_refspread_closed data/arm_widespread

train.csv (the wide layout, columns s<k>_d<d>) and train_scenes.csv are the inputs' in the order
given, sequences renumbered; the test files are the first input's, copied unchanged. The output's
generation.txt names the inputs, so the directory is remade bit for bit from them. Files are
written to a temporary directory beside the output, which then takes the output's name (an old
output moved aside first), so the output is always a whole dataset. Standard library only.
"""

import argparse
import csv
import os
import re
import shutil
import sys
import tempfile

WIDE_COLUMN = re.compile(r"^s(\d+)_d(\d+)$")


def read_wide(path):
    """Returns (rows of t, list of sequences as column lists) of a wide train.csv."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    if header[0] != "t":
        sys.exit(f"concat_datasets: {path}: first column is {header[0]!r}, need 't'")
    sequences = {}
    for index, name in enumerate(header[1:], start=1):
        match = WIDE_COLUMN.match(name)
        if not match:
            sys.exit(f"concat_datasets: {path}: column {name!r} is not s<k>_d<d>")
        sequences.setdefault(int(match.group(1)), []).append((int(match.group(2)), index))
    ordered = []
    for k in sorted(sequences):
        dims = sorted(sequences[k])
        ordered.append([[row[i] for _, i in dims] for row in body])
    return [row[0] for row in body], ordered


def write_dataset(directory, times, sequences, dims, scene_header, scenes, inputs):
    """Writes the concatenated dataset's files into `directory`."""
    with open(os.path.join(directory, "train.csv"), "w", newline="") as f:
        writer = csv.writer(f, lineterminator="\n")
        writer.writerow(["t"] + [f"s{k}_d{d}" for k in range(len(sequences)) for d in range(dims)])
        for step, t in enumerate(times):
            writer.writerow([t] + [value for seq in sequences for value in seq[step]])
    with open(os.path.join(directory, "train_scenes.csv"), "w", newline="") as f:
        writer = csv.writer(f, lineterminator="\n")
        writer.writerow(scene_header)
        for index, row in enumerate(scenes):
            writer.writerow([index] + row[1:])
    for name in ("test.csv", "test.npy", "test_scenes.csv"):
        if os.path.exists(os.path.join(inputs[0], name)):
            shutil.copyfile(os.path.join(inputs[0], name), os.path.join(directory, name))
    with open(os.path.join(directory, "generation.txt"), "w") as f:
        f.write("# scripts/concat_datasets.py: the command that made this dataset from the datasets it names\n")
        f.write("python3 scripts/concat_datasets.py --out DIR " + " ".join(inputs) + "\n")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", required=True, help="the dataset directory to write")
    parser.add_argument("inputs", nargs="+", help="dataset directories, in order")
    args = parser.parse_args()

    times, sequences, scenes, scene_header = None, [], [], None
    for directory in args.inputs:
        t, seqs = read_wide(os.path.join(directory, "train.csv"))
        if times is not None and t != times:
            sys.exit(f"concat_datasets: {directory}/train.csv: its time steps differ from the first input's")
        times = t
        with open(os.path.join(directory, "train_scenes.csv"), newline="") as f:
            rows = list(csv.reader(f))
        if scene_header is not None and rows[0] != scene_header:
            sys.exit(f"concat_datasets: {directory}/train_scenes.csv: its columns differ from the first input's")
        scene_header = rows[0]
        if len(rows) - 1 != len(seqs):
            sys.exit(f"concat_datasets: {directory}: {len(seqs)} sequences but {len(rows) - 1} scenes")
        sequences.extend(seqs)
        scenes.extend(rows[1:])

    dims = len(sequences[0][0])
    parent = os.path.dirname(os.path.abspath(args.out))
    os.makedirs(parent, exist_ok=True)
    staging = tempfile.mkdtemp(dir=parent, prefix=".concat_datasets.")
    try:
        write_dataset(staging, times, sequences, dims, scene_header, scenes, args.inputs)
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise
    # The old output goes aside before the new one takes its name, so that the directory is
    # always a whole dataset, the old one or the new one.
    old = None
    if os.path.exists(args.out):
        old = tempfile.mkdtemp(dir=parent, prefix=".concat_datasets.old.")
        os.rename(args.out, os.path.join(old, "dataset"))
    os.rename(staging, args.out)
    if old is not None:
        shutil.rmtree(old)
    print(f"{args.out}: {len(sequences)} sequences of {len(times)} frames x {dims} dims")


if __name__ == "__main__":
    main()
