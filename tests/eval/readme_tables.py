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

Every Markdown table preceded by a line

    <!-- magtensor-eval-table ARGS -->

is checked against `magtensor-eval ARGS --json` (issue 13): each row's method (the first word
of its first cell) must be an entry of `methods`, and every cell must equal, at the precision
it is written with, the JSON field its column names (COLUMNS below; an unknown column fails,
so no column of such a table goes unchecked). "% of X nT/m" in a header is checked against
the entries' `rms_before_nT_per_m`.
usage: readme_tables.py EVAL SOURCE_DIR FILE.md...
"""
import difflib
import json
import re
import shlex
import subprocess
import sys

from readme_block import norm

EVAL, SOURCE = sys.argv[1], sys.argv[2]
FILES = sys.argv[3:]
MARK = re.compile(r"^<!-- magtensor-eval (.*?) -->\s*$")
TABLE_MARK = re.compile(r"^<!-- magtensor-eval-table (.*?) -->\s*$")
# Column header (up to its first " (") -> JSON field of a methods entry.
COLUMNS = {
    "RMS after": "rms_after_nT_per_m",
    "floor": "floor_nT_per_m",
    "noise floor": "floor_noise_nT_per_m",
    "residual": "residual_percent",
    "eq. (32) compensated": "compensated_eq32_percent",
}
NUMBER = re.compile(r"^([+\-\u2212]?)(\d+)(?:\.(\d+))?(?: ?%)?$")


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


def tables(path):
    lines = open(path, encoding="utf-8").read().splitlines()
    for i, line in enumerate(lines):
        m = TABLE_MARK.match(line)
        if not m:
            continue
        rows = []
        j = i + 1
        while j < len(lines) and lines[j].strip().startswith("|"):
            rows.append((j + 1, [c.strip() for c in lines[j].strip().strip("|").split("|")]))
            j += 1
        yield path, i + 1, m.group(1), rows


def matches(cell, value):
    """cell (as written, e.g. "0.213", "-43.2 %", "100") equals value at its precision."""
    n = NUMBER.match(cell)
    if not n or value is None:
        return False
    decimals = len(n.group(3) or "")
    written = float(n.group(2) + "." + (n.group(3) or "0")) * (-1 if n.group(1) else 1)
    return abs(written - value) <= 0.5 * 10 ** -decimals * (1 + 1e-9)


def column_field(header):
    key = header.split(" (")[0] if not header.startswith("eq. (32)") else header
    return COLUMNS.get(key)


def check_table(path, marker_line, args, rows):
    where = f"{path}:{marker_line}"
    if len(rows) < 3:
        return [f"{where}: marker not followed by a Markdown table"]
    errors = []
    run = subprocess.run([EVAL] + shlex.split(args) + ["--json"], cwd=SOURCE,
                         capture_output=True, text=True, timeout=900)
    if run.returncode != 0:
        return [f"{where}: magtensor-eval {args} --json exited {run.returncode}: {run.stderr}"]
    methods = {m["name"]: m for m in json.loads(run.stdout)["methods"]}
    header = rows[0][1]
    if header[0] != "method":
        return [f"{where}: first column is {header[0]!r}, not 'method'"]
    for c, h in enumerate(header[1:], 1):
        if h != "rank" and column_field(h) is None:
            errors.append(f"{where}: column {h!r} has no JSON field to check it against")
        before = re.search(r"% of ([\d.]+) nT/m", h)
        if before:
            wrong = [m for m in methods.values()
                     if m.get("ok") and not matches(before.group(1), m["rms_before_nT_per_m"])]
            if wrong:
                errors.append(f"{where}: header {h!r}: {wrong[0]['name']} has rms_before "
                              f"{wrong[0]['rms_before_nT_per_m']}")
    for line, cells in rows[2:]:
        name = cells[0].split()[0]
        m = methods.get(name)
        if m is None or not m.get("ok"):
            errors.append(f"{path}:{line}: method {name!r} not in the output of magtensor-eval {args}")
            continue
        for h, cell in zip(header[1:], cells[1:]):
            if h == "rank":
                want = "\u2014" if m["parameter_count"] == 0 else f"{m['rank']}/{m['parameter_count']}"
                ok = cell == want
                value = want
            else:
                field = column_field(h)
                if field is None:
                    continue
                value = m.get(field)
                ok = matches(cell.replace("\u2212", "-"), value)
            if not ok:
                errors.append(f"{path}:{line}: {name}, column {h!r}: README {cell!r}, "
                              f"magtensor-eval prints {value}")
    return errors


outputs = {}
failures = []
count = 0
for path in FILES:
    for file, line, args, rows in tables(path):
        count += 1
        failures += check_table(file, line, args, rows)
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
    failures.append("no <!-- magtensor-eval ... --> block or table found in " + ", ".join(FILES))
for f in failures:
    print("FAIL", f)
print(f"{count} quoted blocks and tables checked, {len(failures)} failures")
sys.exit(1 if failures else 0)
