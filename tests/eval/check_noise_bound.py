#!/usr/bin/env python3
"""Issue 13 (METHOD §10): the noise part of the floor bounds every method's residual from below.

`floor_noise_nT_per_m` is the scored tensors' own per-sample noise carried through the method's
correction. The scored samples are not used to identify, so that noise is independent of the
calibration error and of the model error: E[rms_after^2] = floor_noise^2 + E[rest^2] >= floor_noise^2
for every compensation that maps each sample's own readings. Checked on every shipped scenario
with the shipped seed and SEEDS-1 other seeds (scratch copies): for every method, the mean over
the seeds of (rms_after / floor_noise)^2 is at least 1 - 3 standard errors of that mean (a
one-sided test of the expectation; a single run falls a few % either side). Printed: the
smallest single-run ratio per scenario and the method it belongs to.
usage: check_noise_bound.py EVAL SCENARIO.xml..."""
import json
import math
import os
import subprocess
import sys
import tempfile

from scenario_copies import seed_of, with_seed

SEEDS = 6
EVAL, SCENARIOS = sys.argv[1], sys.argv[2:]
failures = []

with tempfile.TemporaryDirectory() as tmp:
    for path in SCENARIOS:
        text = open(path).read()
        if seed_of(text) is None:
            failures.append(f"{path}: no <seed>")
            continue
        ratios = {}  # method -> list of rms_after / floor_noise, one per seed
        for k in range(SEEDS):
            copy = os.path.join(tmp, f"seed{k}_" + os.path.basename(path))
            with open(copy, "w") as out:
                out.write(with_seed(text, k))
            run = subprocess.run([EVAL, "--scenario", copy, "--json", "--no-localisation"],
                                 capture_output=True, text=True, timeout=600)
            if run.returncode != 0:
                failures.append(f"{path} seed +{k}: exit {run.returncode}: {run.stderr}")
                break
            for m in json.loads(run.stdout)["methods"]:
                if m["ok"]:
                    ratios.setdefault(m["name"], []).append(
                        m["rms_after_nT_per_m"] / m["floor_noise_nT_per_m"])
        if not ratios:
            continue
        worst = min(((r, name) for name, rs in ratios.items() for r in rs))
        line = f"{os.path.basename(path)}: smallest rms_after / floor_noise of {SEEDS} seeds: " \
               f"{worst[0]:.3f} ({worst[1]})"
        for name, rs in sorted(ratios.items(), key=lambda x: min(x[1])):
            sq = [r * r for r in rs]
            mean = sum(sq) / len(sq)
            sd = math.sqrt(sum((x - mean) ** 2 for x in sq) / (len(sq) - 1)) if len(sq) > 1 else 0.0
            se = sd / math.sqrt(len(sq))
            if len(rs) != SEEDS:
                failures.append(f"{path}: {name} ok in {len(rs)} of {SEEDS} runs")
            if mean < 1 - 3 * se:
                failures.append(f"{path}: {name}: mean (rms_after/floor_noise)^2 = {mean:.4f} "
                                f"< 1 - 3 x {se:.4f}: the noise floor is not a lower bound")
            if min(rs) < 2:
                line += f"; {name} {min(rs):.3f}..{max(rs):.3f} (mean square {mean:.3f})"
        print(line)

for f in failures:
    print("FAIL", f)
sys.exit(1 if failures else 0)
