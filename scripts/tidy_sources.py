#!/usr/bin/env python3
"""The translation units of a compile database that hold the given source files.

    python3 scripts/tidy_sources.py BUILD_DIR FILE...

Prints, one per line, each compile-database entry (its file's absolute path) that compiles any of
the FILEs: the file itself, or the unity source (CMake's Unity/unity_<n>_cxx.cxx) that includes it,
so that clang-tidy runs each batch once. Fails naming every FILE no entry compiles: a file left
out of the check must not pass for a clean one. Standard library only.
"""

import json
import os
import re
import sys

UNITY_INCLUDE = re.compile(r'^#include "(.+)"$')


def main():
    if len(sys.argv) < 3:
        sys.exit("usage: tidy_sources.py BUILD_DIR FILE...")
    build, files = sys.argv[1], [os.path.realpath(f) for f in sys.argv[2:]]
    path = os.path.join(build, "compile_commands.json")
    try:
        with open(path) as f:
            database = json.load(f)
    except (OSError, ValueError) as e:
        sys.exit(f"tidy_sources: {path}: {e}")
    wanted = set(files)
    covered, units = set(), []
    for entry in database:
        unit = os.path.realpath(os.path.join(entry.get("directory", ""), entry["file"]))
        holds = {unit}
        if re.search(r"/Unity/unity_\d+_cxx\.cxx$", unit):
            with open(unit) as f:
                holds = {os.path.realpath(m.group(1)) for m in map(UNITY_INCLUDE.match, f) if m}
        if holds & wanted and unit not in units:
            units.append(unit)
            covered |= holds & wanted
    missing = sorted(wanted - covered)
    if missing:
        sys.exit("tidy_sources: no entry of %s compiles %d of the files: %s" %
                 (path, len(missing), ", ".join(os.path.relpath(m) for m in missing)))
    print("\n".join(units))


if __name__ == "__main__":
    main()
