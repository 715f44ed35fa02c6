#!/usr/bin/env python3
"""The README's magtensor-eval figures equal what magtensor-eval prints (issue 12).

Every block in the given Markdown files of the form

    <!-- magtensor-eval ARGS -->
    ```text
    ...lines copied from the output...
    ```

is checked: magtensor-eval is run with ARGS (paths relative to the source tree) and each line
of the block must appear in its output, in the same order (whitespace runs compared as one
space). Lines the README does not quote (rows or tables added later) are allowed, so the check
covers whatever the README quotes without depending on the rest of the output.
usage: readme_tables.py EVAL SOURCE_DIR FILE.md...
"""
import difflib
import re
import shlex
import subprocess
import sys

EVAL, SOURCE = sys.argv[1], sys.argv[2]
FILES = sys.argv[3:]
MARK = re.compile(r"^<!-- magtensor-eval (.*?) -->\s*$")


def norm(line):
    return " ".join(line.split())


def blocks(path):
    lines = open(path, encoding="utf-8").read().splitlines()
    i = 0
    while i < len(lines):
        m = MARK.match(lines[i])
        if not m:
            i += 1
            continue
        start = i + 1
        if start >= len(lines) or not lines[start].startswith("```"):
            yield path, i + 1, m.group(1), None
            i += 1
            continue
        end = start + 1
        while end < len(lines) and not lines[end].startswith("```"):
            end += 1
        yield path, i + 1, m.group(1), [l for l in lines[start + 1:end] if l.strip()]
        i = end + 1


outputs = {}
failures = []
count = 0
for path in FILES:
    for file, line, args, quoted in blocks(path):
        where = f"{file}:{line}"
        if quoted is None:
            failures.append(f"{where}: marker not followed by a ``` block")
            continue
        count += 1
        if args not in outputs:
            run = subprocess.run([EVAL] + shlex.split(args), cwd=SOURCE, capture_output=True,
                                 text=True, timeout=900)
            if run.returncode != 0:
                failures.append(f"{where}: magtensor-eval {args} exited {run.returncode}: {run.stderr}")
                outputs[args] = []
                continue
            outputs[args] = [norm(l) for l in run.stdout.splitlines() if l.strip()]
        printed = outputs[args]
        pos = 0
        for q in quoted:
            n = norm(q)
            try:
                pos = printed.index(n, pos) + 1
            except ValueError:
                near = difflib.get_close_matches(n, printed, n=1, cutoff=0.3)
                failures.append(f"{where}: README line not printed (in this order) by "
                                f"magtensor-eval {args}:\n    README:  {q.strip()}\n"
                                f"    printed: {near[0] if near else '(nothing similar)'}")
                break

if count == 0:
    failures.append("no <!-- magtensor-eval ... --> block found in " + ", ".join(FILES))
for f in failures:
    print("FAIL", f)
print(f"{count} quoted blocks checked, {len(failures)} failures")
sys.exit(1 if failures else 0)
