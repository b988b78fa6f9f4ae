#!/usr/bin/env bash
# Checks that every relative link and image in README.md, docs/**/*.md and the folders' README.md
# files points at a file of the repository, and that a link's #anchor names a heading of the
# Markdown file it points at (GitHub's heading ids). Prints every dead link; exits 1 if any.
set -euo pipefail
cd "$(dirname "$0")/.."
python3 - README.md $(find docs -name '*.md' | sort) $(ls */README.md) <<'PY'
import os, re, sys

LINK = re.compile(r'!?\[(?:[^\]`]|`[^`]*`)*\]\(([^()\s]+)(?:\s+"[^"]*")?\)')


def prose(path, keep_code=False):
    """The file's lines outside fenced code blocks, with inline code removed unless keep_code."""
    fenced = False
    for number, line in enumerate(open(path, encoding="utf-8"), 1):
        if line.lstrip().startswith("```"):
            fenced = not fenced
            continue
        if not fenced:
            yield number, line if keep_code else re.sub(r"`[^`]*`", "``", line)


def heading_ids(path):
    ids, seen = set(), {}
    # A heading's code is part of its id, as on GitHub: "### `glean defaults MODEL`".
    for _, line in prose(path, keep_code=True):
        m = re.match(r"#{1,6}\s+(.*?)\s*#*\s*$", line)
        if not m:
            continue
        text = re.sub(r"[`*_]", "", m.group(1))
        slug = re.sub(r"[^\w\- ]", "", text.lower()).replace(" ", "-")
        n = seen.get(slug, 0)
        seen[slug] = n + 1
        ids.add(slug if n == 0 else f"{slug}-{n}")
    return ids


dead = 0
for source in sys.argv[1:]:
    for number, line in prose(source):
        # Inline code was blanked above, so link texts written as code keep their brackets only.
        for target in LINK.findall(line.replace("``", "x")):
            if re.match(r"[a-z]+:", target):  # http:, https:, mailto:
                continue
            path, _, anchor = target.partition("#")
            resolved = os.path.normpath(os.path.join(os.path.dirname(source), path)) if path else source
            problem = None
            if not os.path.exists(resolved):
                problem = "no such file"
            elif anchor and resolved.endswith(".md") and anchor not in heading_ids(resolved):
                problem = f"no heading #{anchor}"
            if problem:
                print(f"{source}:{number}: {target}: {problem}")
                dead += 1
print(f"{len(sys.argv) - 1} files checked, {dead} dead links")
sys.exit(1 if dead else 0)
PY
