#!/usr/bin/env python3
"""Issue 13 (METHOD §10): how robust the vehicle scenario's refined-localisation figures are.

For the shipped vehicle.xml with other seeds and with the target moved (copies in a temporary
directory; nothing else changed), prints the refined fit's median position error after the eddy
method against the same copy without the vehicle, and against the copy whose hull's response
to the target's field is made uniform (<vehicle response="uniform">), and with the eddy method
plus a simulated range model of the vehicle (--range-model RANGE). Asserted: in every case the
uniform-response copy and the range-model run are within 2x of the vehicle-free one (the
attribution of the refined goal's miss to the non-uniform re-radiation, and its correction, hold
across cases), and the eddy method's refined fit is never worse than 5x. With README.md as third argument, the block after
"<!-- eval.vehicle_localisation_spread -->" must be printed.
usage: vehicle_spread.py EVAL vehicle.xml [README.md]"""
import os
import re
import sys
import tempfile

from readme_block import check_block
from scenario_copies import eval_json, seed_of, uniform_response, with_seed, without_vehicle

EVAL, SCENARIO = sys.argv[1], sys.argv[2]
README = sys.argv[3] if len(sys.argv) > 3 else None
SEEDS = 4                                   # shipped seed + 1 ... + 4
RANGE = "0.2,0.1,1"  # simulated range model: 20 % sd on every chi entry, 10 cm on positions
TARGETS = ["0 0 35", "0 0 45", "0 0 50", "5 0 40", "0 8 40", "-10 5 40", "0 -6 38"]  # m
failures, printed = [], []


def say(line):
    print(line, flush=True)
    printed.append(line)


def refined(path, compensation, method, extra=()):
    doc = eval_json(EVAL, path, ["--method", method, "--localisation-compensation", compensation, *extra])
    return doc["localisation"]["refined"]["position_error_median_percent"]


text = open(SCENARIO).read()
seed = seed_of(text)
target = re.search(r"<dipole>\s*<position unit=\"m\">([^<]*)</position>", text)
cases = [(f"seed {seed} (shipped)", text)]
for k in range(1, SEEDS + 1):
    cases.append((f"seed {seed + k}", with_seed(text, k)))
for t in TARGETS:
    cases.append((f"target at ({t}) m", text[:target.start(1)] + t + text[target.end(1):]))

ratios, uniform_ratios, range_ratios = [], [], []
with tempfile.TemporaryDirectory() as tmp:
    path = os.path.join(tmp, "case.xml")
    for label, t in cases:
        variants = {}
        for name, body in [("vehicle", t), ("none", without_vehicle(t)), ("uniform", uniform_response(t))]:
            with open(path, "w") as out:
                out.write(body)
            variants[name] = (refined(path, "sensor-level", "none") if name == "none"
                              else refined(path, "sensor-level-eddy", "sensor-level-eddy"))
            if name == "vehicle":
                variants["range"] = refined(path, "sensor-level-eddy", "none", ["--range-model", RANGE])
        r, ru = variants["vehicle"] / variants["none"], variants["uniform"] / variants["none"]
        rr = variants["range"] / variants["none"]
        ratios.append(r)
        uniform_ratios.append(ru)
        range_ratios.append(rr)
        say(f"{label:24s} refined: vehicle {variants['vehicle']:.3f} %, no vehicle {variants['none']:.3f} % "
            f"(x{r:.2f}); response made uniform {variants['uniform']:.3f} % (x{ru:.2f}); "
            f"range model {variants['range']:.3f} % (x{rr:.2f})")
        if rr > 2.0:
            failures.append(f"{label}: with the range model refined x{rr:.2f} of no vehicle (goal 2)")
        if ru > 2.0:
            failures.append(f"{label}: uniform-response refined x{ru:.2f} of no vehicle (attribution fails)")
        if r > 5.0:
            failures.append(f"{label}: refined x{r:.2f} of no vehicle")
say(f"refined with the vehicle / without, over {len(cases)} cases: x{min(ratios):.2f} to x{max(ratios):.2f} "
    f"({sum(r <= 2.0 for r in ratios)} of {len(cases)} within 2x); response made uniform: "
    f"x{min(uniform_ratios):.2f} to x{max(uniform_ratios):.2f}; with the range model ({RANGE}): "
    f"x{min(range_ratios):.2f} to x{max(range_ratios):.2f}")
if README:
    failures += check_block(README, "<!-- eval.vehicle_localisation_spread -->", printed)
for f in failures:
    print("FAIL", f)
sys.exit(1 if failures else 0)
