"""Scratch copies of a shipped scenario for the issue-13 checks (METHOD §10), made by editing its
text so that everything else stays as shipped, and magtensor-eval --json run on them."""
import json
import re
import subprocess
import sys

SEED = re.compile(r"<seed>(\d+)</seed>")


def seed_of(text):
    m = SEED.search(text)
    return int(m.group(1)) if m else None


def with_seed(text, k):
    """The copy whose <seed> is the shipped one + k."""
    m = SEED.search(text)
    return text[:m.start(1)] + str(int(m.group(1)) + k) + text[m.end(1):]


def without_vehicle(text):
    a, b = text.index("<vehicle>"), text.index("</vehicle>") + len("</vehicle>")
    return text[:a] + text[b:]


def uniform_response(text):
    """The hull responds, for each sensor, to the field at that sensor (FORMAT.md)."""
    a = text.index("<vehicle>")
    return text[:a] + '<vehicle response="uniform">' + text[a + len("<vehicle>"):]


def eval_json(exe, scenario, args, timeout=600):
    """magtensor-eval --scenario SCENARIO --json ARGS; its stderr and exit 1 if it fails."""
    out = subprocess.run([exe, "--scenario", scenario, "--json", *args],
                         capture_output=True, text=True, timeout=timeout)
    if out.returncode != 0:
        print(out.stderr)
        sys.exit(1)
    return json.loads(out.stdout)
