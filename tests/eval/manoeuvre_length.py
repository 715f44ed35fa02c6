#!/usr/bin/env python3
"""Issue 13 (METHOD §10): how far sensor-level sits above the pass-noise floor, against the
manoeuvre's length, on the issue's configuration (a 0.4 m array with 0.02 nT noise).

The configuration is a copy of paper.xml (in a temporary directory, not shipped) with the three
baselines set to 0.4 m, the noise to 0.02 nT and the uniform-field manoeuvre to 400 and to 4000
samples. Printed for sensor-level and tolles-lawson: rms_after / floor_noise (the pass-noise
floor) and rms_after / floor (with the Cramér-Rao calibration term). Asserted: the calibration
term falls about as 1/sqrt(N) (ratio 400 -> 4000 between 2.5 and 4.5), sensor-level's excess
over its floor shrinks with the manoeuvre's length, and at 4000 samples both methods are within
5 % of their floors.
With README.md as third argument, the block after "<!-- eval.manoeuvre_length -->" must be printed.
usage: manoeuvre_length.py EVAL paper.xml [README.md]"""
import os
import sys
import tempfile

from readme_block import check_block
from scenario_copies import eval_json

EVAL, PAPER = sys.argv[1], sys.argv[2]
README = sys.argv[3] if len(sys.argv) > 3 else None
failures, printed = [], []


def say(line):
    print(line, flush=True)
    printed.append(line)


def edit(text, old, new):
    if old not in text:
        sys.exit(f"{PAPER}: '{old}' not found: the copy cannot be made")
    return text.replace(old, new)


text = open(PAPER).read()
for axis in ["1.0 0 0", "0 1.0 0", "0 0 1.0"]:
    text = edit(text, f'<position unit="m">{axis}</position>',
                f'<position unit="m">{axis.replace("1.0", "0.4")}</position>')
text = edit(text, '<noise unit="nT">0.05</noise>', '<noise unit="nT">0.02</noise>')
results = {}
with tempfile.TemporaryDirectory() as tmp:
    for n in (400, 4000):
        path = os.path.join(tmp, f"manoeuvre{n}.xml")
        with open(path, "w") as out:
            out.write(edit(text, 'name="manoeuvre" samples="400"', f'name="manoeuvre" samples="{n}"'))
        doc = eval_json(EVAL, path, ["--no-localisation", "--method", "sensor-level", "--method", "tolles-lawson"])
        for m in doc["methods"]:
            results[(m["name"], n)] = m
            say(f"0.4 m array, 0.02 nT, {n:4d}-sample manoeuvre, {m['name']:13s}: rms {m['rms_after_nT_per_m']:.4f}, "
                f"pass-noise floor {m['floor_noise_nT_per_m']:.4f} (x{m['rms_after_nT_per_m'] / m['floor_noise_nT_per_m']:.2f}), "
                f"floor {m['floor_nT_per_m']:.4f} (x{m['rms_after_nT_per_m'] / m['floor_nT_per_m']:.2f}; "
                f"calibration term {m['floor_calibration_nT_per_m']:.4f})")
for name in ["sensor-level", "tolles-lawson"]:
    a, b = results[(name, 400)], results[(name, 4000)]
    shrink = a["floor_calibration_nT_per_m"] / b["floor_calibration_nT_per_m"]
    if not 2.5 <= shrink <= 4.5:
        failures.append(f"{name}: calibration term 400 -> 4000 shrinks x{shrink:.2f}, not ~sqrt(10)")
    if b["rms_after_nT_per_m"] > 1.05 * b["floor_nT_per_m"]:
        failures.append(f"{name}: 4000 samples, x{b['rms_after_nT_per_m'] / b['floor_nT_per_m']:.3f} its floor")
sl4, sl40 = results[("sensor-level", 400)], results[("sensor-level", 4000)]
if sl4["rms_after_nT_per_m"] / sl4["floor_nT_per_m"] <= sl40["rms_after_nT_per_m"] / sl40["floor_nT_per_m"]:
    failures.append("sensor-level's excess over its floor does not shrink with the manoeuvre's length")
if README:
    failures += check_block(README, "<!-- eval.manoeuvre_length -->", printed)
for f in failures:
    print("FAIL", f)
sys.exit(1 if failures else 0)
