#!/usr/bin/env python3
"""Multi-process test of the target list over DDS (issue 12), run by ctest.

The real processes in their own DDS domain on loopback: localisation, compensation,
identification (sensor-level) and acquisition of deploy/scenarios/targets.xml (five dipoles on
a 1.6 km line, the last two overlapping), fed as in mp_localisation.py: the scenario recorded
to CSV, the manoeuvre written to a FIFO, the survey only once compensator and localiser applied
the identifier's calibration, and then paced by the localiser's progress (feed_paced: it never
drops a sample, however loaded the machine). Waits on log conditions with timeouts, never on sleeps; always
stops and reaps the children and fails on Fast DDS shared-memory files left behind.

Once the localiser has closed as many targets as magtensor-eval lists offline, a late-joining
magtensor-record subscribes to magtensor/target (TRANSIENT_LOCAL) and must receive the whole
list as published. Checks on that list:
  - for every entry of magtensor-eval's offline list a CLOSED entry within 0.1 % of range of
    it (1 % for a flagged one: its position is a single-dipole guess at two sources), with the same confident / overlapping verdicts and overlapping sample ranges; any other
    entry must be flagged (not confident) and far (> 60 m) from every true target;
  - every standalone true target found by a confident entry within 1 % of its closest range;
  - the overlapping pair: no confident entry near it, its entries flagged overlapping with reason
    bits and an "overlapping fields" quality text, and resolved by the joint two-dipole fit: for
    each of the two, an entry of the pair (pair_target_id set) within 1 % of its range.

usage: mp_targets.py --bin DIR --source DIR --domain N --work DIR
"""
import json
import os
import subprocess
import sys
import xml.etree.ElementTree as ET

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "multiprocess"))
sys.path.insert(0, os.path.join(HERE, "..", "..", "components", "tools"))
sys.path.insert(0, HERE)
from magtensor_launch import check  # noqa: E402
import mp_harness  # noqa: E402
from mp_localisation import record_rows, run_on_fifo, starter  # noqa: E402

OVERLAP_BITS = {1: "residual", 2: "disagreement", 4: "neighbour", 8: "unresolved"}


def scenario_dipoles(path):
    root = ET.parse(path).getroot()
    out = []
    for d in root.findall("environment/dipole"):
        out.append(([float(v) for v in d.find("position").text.split()],
                    [float(v) for v in d.find("moment").text.split()]))
    check(len(out) >= 3, f"{path}: expected several dipoles")
    return out


def dist(a, b):
    return sum((x - y) ** 2 for x, y in zip(a, b)) ** 0.5


def vec(v):
    return [v["x"], v["y"], v["z"]]


def run(opts, procs):
    scenario = os.path.join(opts.source, "deploy", "scenarios", "targets.xml")
    start = starter(opts, procs)

    # magtensor-eval's offline target list of the same scenario.
    ev = subprocess.run([os.path.join(opts.bin, "magtensor-eval"), "--scenario", scenario, "--method", "none",
                         "--json"], capture_output=True, text=True, timeout=300)
    check(ev.returncode == 0, f"magtensor-eval failed: {ev.stderr[-2000:]}")
    offline = json.loads(ev.stdout)["localisation"]["targets"]
    check(len(offline) >= 4, f"offline list has only {len(offline)} entries")

    rows, first_pass = record_rows(start, "record-csv", os.path.join(opts.work, "targets.csv"), 300,
                                   "--scenario", scenario)
    loc, comp, ident, _ = run_on_fifo(opts, start, rows, first_pass, 300)
    # Every offline target closed by the localiser (each close is logged).
    closed = set()
    i = 0
    while len(closed) < len(offline):
        m, i = loc.wait_log(r"event=target target_id=(\d+) state=closed", 120, i)
        closed.add(int(m.group(1)))
        i += 1

    # A late joiner gets the list (TRANSIENT_LOCAL, one sample per target).
    rec_dir = os.path.join(opts.work, "late")
    late = start("late-record", "magtensor-record", "record.xml", "--out", rec_dir, "--topics", "target",
                 "--until", f"target={len(offline)}", "--linger-ms", "500", "--timeout-ms", "30000")
    check(late.wait_exit(60) == 0, f"late recorder did not receive {len(offline)} targets; log: {late.log_path}")
    for p in (loc, comp, ident):
        check(p.stop() == 0, f"{p.name} did not shut down cleanly; log: {p.log_path}")
    with open(os.path.join(rec_dir, "target.jsonl")) as f:
        samples = [json.loads(l)["sample"] for l in f.read().splitlines()[1:]]
    listed = {}
    for s in samples:
        listed[s["target_id"]] = s  # the newest state of each instance
    check(all(s["state"] == "TARGET_CLOSED" for s in listed.values()),
          f"open entries left: {[s['target_id'] for s in listed.values() if s['state'] != 'TARGET_CLOSED']}")
    truths = scenario_dipoles(scenario)
    true_figs = json.loads(ev.stdout)["localisation"]["true_targets"]
    report, matched = [], set()
    for o in offline:
        # The DDS entry nearest the offline one (ids may differ: see "extra" below).
        d = min(listed.values(), key=lambda t: dist(vec(t["position"]), o["position_m"]))
        matched.add(d["target_id"])
        diff = 100 * dist(vec(d["position"]), o["position_m"]) / o["closest_range_m"]
        # A flagged entry's position is a single-dipole guess at two sources: same anomaly, 1 %.
        limit = 0.1 if o["confident"] else 1.0
        check(diff <= limit, f"offline target {o['id']} at {o['position_m']}: nearest DDS entry {d['target_id']} at "
                            f"{vec(d['position'])} differs by {diff:.4f} % of range (limit {limit} %)")
        check(d["confident"] == o["confident"] and d["overlapping"] == o["overlapping"],
              f"target {o['id']}: DDS confident/overlapping {d['confident']}/{d['overlapping']}, offline "
              f"{o['confident']}/{o['overlapping']} ({d['quality_detail']})")
        check(d["overlapping"] == (d["overlap_reasons"] != 0), f"target {d['target_id']}: overlap flag and reasons disagree")
        check(d["first_sequence"] <= o["last_sample"] and o["first_sample"] <= d["last_sequence"],
              f"target {o['id']}: DDS samples {d['first_sequence']}-{d['last_sequence']} do not overlap the offline "
              f"{o['first_sample']}-{o['last_sample']}")
        report.append(f"{o['id']}->{d['target_id']} {diff:.4f} %")
    # The stream's background is not the batch one, so a fringe anomaly may be separated
    # differently: an extra entry is allowed only if flagged and far from every true target.
    extra = [t for t in listed.values() if t["target_id"] not in matched]
    for t in extra:
        near = min(dist(vec(t["position"]), p) for p, _ in truths)
        check(not t["confident"] and near > 60, f"extra DDS entry {t['target_id']} ({t['quality_detail']}) is "
                                                f"{'confident' if t['confident'] else 'flagged'}, {near:.0f} m from a true target")

    found = []
    for k, (pos, _) in enumerate(truths):
        cpa = true_figs[k]["closest_range_m"]  # closest approach of the line (offline figures)
        near = [t for t in listed.values() if dist(vec(t["position"]), pos) <= 0.01 * cpa]
        overlapping_pair = any(dist(pos, q) < 60 for j, (q, _) in enumerate(truths) if j != k)
        if overlapping_pair:
            check(not any(t["confident"] for t in listed.values() if dist(vec(t["position"]), pos) < 60),
                  f"true target {k + 1} of the overlapping pair has a confident entry near it")
            flagged = [t for t in listed.values() if t["overlapping"] and dist(vec(t["position"]), pos) < 60]
            check(flagged, f"true target {k + 1} of the overlapping pair: no flagged entry near it")
            for t in flagged:
                check("overlapping fields" in t["quality_detail"], f"target {t['target_id']}: {t['quality_detail']}")
            # The joint two-dipole fit: an entry of a pair within 1 % of range of this target.
            pair = [t for t in flagged if t["pair_target_id"] != 0 and dist(vec(t["position"]), pos) <= 0.01 * cpa]
            check(pair, f"true target {k + 1} of the overlapping pair: no pair entry within 1 % of range "
                        f"({[(t['target_id'], vec(t['position'])) for t in flagged]})")
            err = 100 * dist(vec(pair[0]["position"]), pos) / cpa
            found.append(f"T{k + 1} flagged ({'+'.join(v for b, v in OVERLAP_BITS.items() if pair[0]['overlap_reasons'] & b)}),"
                         f" pair entry {pair[0]['target_id']}<->{pair[0]['pair_target_id']} at {err:.3f} %")
        else:
            conf = [t for t in near if t["confident"]]
            check(conf, f"true target {k + 1} at {pos}: no confident entry within 1 % of range {cpa:.1f} m")
            err = min(100 * dist(vec(t["position"]), pos) / cpa for t in conf)
            found.append(f"T{k + 1} {err:.4f} %")
    print(f"{len(listed)} targets over DDS (late joiner); magtensor-eval's {len(offline)} matched within "
          f"{', '.join(report)} of range; {len(extra)} extra, flagged: "
          f"{[(t['target_id'], t['overlap_reasons']) for t in extra]}; truth: {'; '.join(found)}")


if __name__ == "__main__":
    sys.exit(mp_harness.run_cases(lambda s: run(s.opts, s.procs)))
