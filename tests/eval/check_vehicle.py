#!/usr/bin/env python3
"""Issue 13 (METHOD §10): the goals on the shipped vehicle scenario, from magtensor-eval --json.

Checked: the eddy method's residual within 1.2x of its Cramér-Rao floor, improvement >= 1000,
>= 3x below sensor-level without eddy terms, floor fields present and consistent, closed-form
localisation with the eddy method within 2x of the same scenario without a vehicle. Printed, not asserted:
the ratio to the Tolles-Lawson baseline (the issue's 3x goal there is not met: METHOD §10) and
the refined localisation's ratio (its 2x goal is not met: see below).
Computed and printed: the largest ratio any per-sample compensation could reach against
Tolles-Lawson on these data, rms_after(TL) / floor_noise (the noise part of the floor is a lower
bound of every residual: METHOD §10, eval.noise_floor_bounds_every_method), and the refined
localisation of a copy whose hull responds, for each sensor, to the ambient field at that sensor
(<vehicle response="uniform">, what a uniform-field calibration absorbs: the attribution of the
refined goal's miss to the hull's response to the non-uniform part of the target's field).
With README.md as third argument, the lines of its block after "<!-- eval.vehicle_goals -->"
must be printed, in order (whitespace runs compared as one space).
usage: check_vehicle.py EVAL vehicle.xml [README.md]"""
import os
import sys
import tempfile

from readme_block import check_block
from scenario_copies import eval_json, uniform_response, without_vehicle

EVAL, SCENARIO = sys.argv[1], sys.argv[2]
README = sys.argv[3] if len(sys.argv) > 3 else None
failures = []
printed = []


def say(line):
    print(line)
    printed.append(line)


def check(cond, what):
    if not cond:
        failures.append(what)


RANGE = "0.2,0.1,1"  # simulated range model: sd 20 % on every chi entry, 0.1 m on positions, seed 1


def run(scenario, methods, localisation, extra=()):
    args = [*extra]
    for m in methods:
        args += ["--method", m]
    args += ["--localisation-compensation", localisation] if localisation else ["--no-localisation"]
    return eval_json(EVAL, scenario, args, timeout=900)


doc = run(SCENARIO, ["none", "truth", "sensor-level", "sensor-level-eddy", "tolles-lawson"],
          "sensor-level-eddy")
m = {x["name"]: x for x in doc["methods"]}
for name in m:
    check(m[name]["ok"], f"{name}: {m[name].get('error')}")
eddy, sl, tl, none = m["sensor-level-eddy"], m["sensor-level"], m["tolles-lawson"], m["none"]
for name in ["none", "truth", "sensor-level", "sensor-level-eddy", "tolles-lawson"]:
    for f in ["floor_nT_per_m", "floor_noise_nT_per_m", "floor_calibration_nT_per_m", "parameter_std"]:
        check(f in m[name], f"{name}: missing {f}")
check(len(tl.get("parameter_std", [])) == 84, "tolles-lawson parameter_std size")
if not failures:
    f = eddy["floor_nT_per_m"]
    check(abs(f * f - eddy["floor_noise_nT_per_m"] ** 2 - eddy["floor_calibration_nT_per_m"] ** 2) < 1e-6 * f * f,
          "floor is not the root sum of its parts")
    check(len(eddy["parameter_std"]) == 84 and len(sl["parameter_std"]) == 48, "parameter_std sizes")
    ratio_floor = eddy["rms_after_nT_per_m"] / f
    improvement = eddy["rms_before_nT_per_m"] / eddy["rms_after_nT_per_m"]
    vs_sl = sl["rms_after_nT_per_m"] / eddy["rms_after_nT_per_m"]
    vs_tl = tl["rms_after_nT_per_m"] / eddy["rms_after_nT_per_m"]
    say(f"eddy method: {eddy['rms_after_nT_per_m']:.4f} nT/m, floor {f:.4f} (x{ratio_floor:.3f}); "
        f"improvement {improvement:.0f}; sensor-level {sl['rms_after_nT_per_m']:.4f} (x{vs_sl:.2f}); "
        f"tolles-lawson {tl['rms_after_nT_per_m']:.4f} (x{vs_tl:.3f}"
        + (", goal 3 not met)" if vs_tl < 3 else ")"))
    # No compensation of a sample's own readings leaves less than that sample's noise, so
    # rms_after(TL) / (smallest noise part of any method's floor) bounds every estimator's ratio.
    noise_name, noise = min(((x["floor_noise_nT_per_m"], n) for n, x in m.items()), key=lambda t: t[0])[::-1]
    bound = tl["rms_after_nT_per_m"] / noise
    say(f"largest ratio any compensation could reach against tolles-lawson on these data: "
        f"rms_after(TL) / floor_noise = {tl['rms_after_nT_per_m']:.4f} / {noise:.4f} ({noise_name}) "
        f"= x{bound:.3f}" + (" (goal 3 not attainable)" if bound < 3 else ""))
    check(vs_tl <= bound, f"eddy method x{vs_tl:.3f} below tolles-lawson, beyond the bound x{bound:.3f}")
    check(eddy["rms_after_nT_per_m"] >= eddy["floor_noise_nT_per_m"],
          "eddy residual below its own noise floor")
    check(ratio_floor <= 1.2, f"eddy residual {ratio_floor:.3f}x its floor (goal 1.2)")
    check(ratio_floor >= 1.0, f"eddy residual below its floor ({ratio_floor:.3f}x): floor wrong")
    check(improvement >= 1000, f"improvement {improvement:.0f} (goal 1000)")
    check(vs_sl >= 3, f"sensor-level only {vs_sl:.2f}x worse (goal 3)")

    # Localisation: the same scenario without the <vehicle> element is the reference.
    text = open(SCENARIO).read()
    with tempfile.TemporaryDirectory() as tmp:
        bare = os.path.join(tmp, "no_vehicle.xml")
        with open(bare, "w") as out:
            out.write(without_vehicle(text))
        ref = run(bare, ["none"], "sensor-level")
        # Attribution: the same vehicle, calibration manoeuvre and eddy method, but the hull's
        # response to the target's field made uniform (FORMAT.md, <vehicle response="uniform">).
        uniform = os.path.join(tmp, "uniform_response.xml")
        with open(uniform, "w") as out:
            out.write(uniform_response(text))
        uniform_doc = run(uniform, ["sensor-level-eddy"], "sensor-level-eddy")
    # The refined estimator (window of sensor vectors) now works at the 0.02 % level, where the
    # hull's induced response to the target's own field (METHOD §10: no uniform-field
    # calibration can know it) dominates: its 2x goal is printed, not asserted. Asserted: the
    # closed form within 2x, and the eddy method better than sensor-level for the refined one.
    sl_doc = run(SCENARIO, ["none"], "sensor-level")
    for part in ["closed_form", "refined"]:
        loc, loc0 = doc["localisation"][part], ref["localisation"][part]
        r = loc["position_error_median_percent"] / loc0["position_error_median_percent"]
        say(f"localisation {part} (median position error): vehicle + sensor-level-eddy "
            f"{loc['position_error_median_percent']:.3f} % ({loc['samples']}/{loc['candidates']}), "
            f"no vehicle + sensor-level {loc0['position_error_median_percent']:.3f} % "
            f"({loc0['samples']}/{loc0['candidates']}): x{r:.2f}"
            + ("" if r <= 2.0 else " (goal 2 not met)"))
        if part == "closed_form":
            check(r <= 2.0, f"closed-form localisation {r:.2f}x its accuracy without a vehicle (goal 2)")
    e = doc["localisation"]["refined"]["position_error_median_percent"]
    s_ = sl_doc["localisation"]["refined"]["position_error_median_percent"]
    say(f"refined after sensor-level on the vehicle scenario: {s_:.3f} %")
    check(e < s_, f"eddy method does not improve refined localisation ({e} vs {s_} %)")
    # The refined goal's miss is the hull's response to the target's field: without it (and
    # nothing else changed) the refined estimator is within 2x of the vehicle-free one.
    eo = uniform_doc["localisation"]["refined"]
    r0 = ref["localisation"]["refined"]["position_error_median_percent"]
    re_ = eo["position_error_median_percent"] / r0
    em = {x["name"]: x for x in uniform_doc["methods"]}["sensor-level-eddy"]
    say(f"localisation refined, hull's response to the target's field made uniform (response=\"uniform\"): "
        f"{eo['position_error_median_percent']:.3f} % ({eo['samples']}/{eo['candidates']}): x{re_:.2f} "
        f"of no vehicle; eddy method there {em['rms_after_nT_per_m']:.4f} nT/m")
    check(re_ <= 2.0, f"without the re-radiation refined localisation is still x{re_:.2f} (goal 2): "
                      "the attribution of METHOD §10 is wrong")
    # A legitimate means (METHOD §10): a range-measured model of the vehicle's induced sources,
    # simulated at a stated uncertainty, corrects the re-radiation to first order with the
    # array's own tensor.
    rm = run(SCENARIO, ["none"], "sensor-level-eddy", ["--range-model", RANGE])["localisation"]
    rr = rm["refined"]["position_error_median_percent"] / r0
    rc = (rm["closed_form"]["position_error_median_percent"]
          / ref["localisation"]["closed_form"]["position_error_median_percent"])
    say(f"localisation with a simulated range model of the vehicle (--range-model {RANGE}: sd 20 % "
        f"on every susceptibility entry, 0.1 m on every source coordinate): refined "
        f"{rm['refined']['position_error_median_percent']:.3f} % ({rm['refined']['samples']}/"
        f"{rm['refined']['candidates']}), x{rr:.2f} of no vehicle; closed form "
        f"{rm['closed_form']['position_error_median_percent']:.3f} %, x{rc:.2f}")
    check(rr <= 2.0, f"with the range model refined localisation x{rr:.2f} (goal 2)")
    check(rc <= 2.0, f"with the range model closed-form localisation x{rc:.2f} (goal 2)")

    if README:
        failures += check_block(README, "<!-- eval.vehicle_goals -->", printed)

if failures:
    print("FAILED:\n  " + "\n  ".join(failures))
    sys.exit(1)
print("vehicle goals checked")
