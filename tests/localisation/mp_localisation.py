#!/usr/bin/env python3
"""Multi-process test of magtensor-localisation (issue 5) on loopback, run by ctest.

Starts the real processes in their own DDS domain: localisation, compensation, identification
(sensor-level method) and acquisition (reference scenario, as fast as possible: manoeuvre
first, then the pass). Waits on log conditions with timeouts, never on sleeps; always stops
and reaps the children and fails on Fast DDS shared-memory files left behind (helpers of
components/tools/magtensor_launch.py, shared with tests/multiprocess).

Checks: the calibration reaches the localiser, which re-estimates the background from the
manoeuvre's tensors it received before any calibration existed; target estimates are published
at the configured rate (1 s of source time); the refined estimates within 60 m of the target
(estimated range) are within 0.5 % of range of the scenario's dipole (median).

usage: mp_localisation.py --bin DIR --source DIR --domain N --work DIR
"""
import argparse
import os
import re
import statistics
import sys
import xml.etree.ElementTree as ET

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "components", "tools"))
from magtensor_launch import LaunchError, Proc, check, shm_files, stop_and_clean  # noqa: E402


def scenario_dipole(path):
    """The (single) dipole of the scenario file, world frame: position m, moment A·m²."""
    root = ET.parse(path).getroot()
    d = root.find("environment/dipole")
    check(d is not None, f"{path}: no <environment><dipole>")
    pos = [float(v) for v in d.find("position").text.split()]
    mom = [float(v) for v in d.find("moment").text.split()]
    return pos, mom


def run(opts, procs):
    cfg = os.path.join(opts.source, "deploy", "config")
    scenario = os.path.join(opts.source, "deploy", "scenarios", "paper.xml")

    def start(name, exe, config, *extra):
        p = Proc(name, [os.path.join(opts.bin, exe), "--config", os.path.join(cfg, config),
                        "--domain", str(opts.domain), *extra], opts.work)
        procs.append(p)
        return p

    loc = start("localisation", "magtensor-localisation", "localisation.xml")
    comp = start("compensation", "magtensor-compensation", "compensation.xml")
    ident = start("identification", "magtensor-identification", "identification-sensor-level.xml")
    loc.wait_log(r"event=tensor_writer_matched count=1", 30)
    ident.wait_log(r"event=identifier_ready", 30)
    acq = start("acquisition", "magtensor-acquisition", "acquisition.xml", "--pace", "fast",
                "--wait-readers", "2")
    check(acq.wait_exit(120) == 0, f"acquisition failed; log: {acq.log_path}")

    m, _ = loc.wait_log(r"event=calibration_applied version=(\d+) method=(\S+) history=(\d+) quiet_samples=(\d+)", 60)
    check(m.group(2) == "sensor-level", f"localiser applied {m.group(0)}")
    check(int(m.group(4)) >= 100, f"too few quiet manoeuvre samples for the background: {m.group(0)}")
    # The pass ends at sequence 649: wait for an estimate from its last second.
    loc.wait_log(r"event=target_estimate .* last_sequence=6[4-9]\d", 60)
    for p in (loc, comp, ident):
        check(p.stop() == 0, f"{p.name} did not shut down cleanly; log: {p.log_path}")

    rx = re.compile(r"event=target_estimate target_id=(\d+) kind=(\S+) x_m=(\S+) y_m=(\S+) z_m=(\S+) "
                    r"moment_Am2=(\S+) range_m=(\S+) quality=(\S+) .*last_sequence=(\d+)")
    est = [rx.search(l) for l in loc.lines]
    est = [e for e in est if e]
    check(len(est) >= 10, f"only {len(est)} target estimates; log: {loc.log_path}")
    seqs = [int(e.group(9)) for e in est]
    check(all(b - a >= 10 for a, b in zip(seqs, seqs[1:])),
          f"estimates closer than the 1 s period (10 samples): {seqs}")
    (x0, y0, z0), mom = scenario_dipole(scenario)
    mnorm = sum(c * c for c in mom) ** 0.5
    pos_err, mom_err = [], []
    for e in est:
        if e.group(2) != "refined" or float(e.group(7)) > 60.0:
            continue
        x, y, z, r = (float(e.group(i)) for i in (3, 4, 5, 7))
        pos_err.append(100 * ((x - x0) ** 2 + (y - y0) ** 2 + (z - z0) ** 2) ** 0.5 / r)
        mom_err.append(100 * abs(float(e.group(6)) - mnorm) / mnorm)
    check(len(pos_err) >= 5, f"only {len(pos_err)} refined estimates within 60 m")
    check(len({e.group(1) for e in est}) == 1, "one pass, one target: target_id changed")
    med = statistics.median(pos_err)
    check(med <= 0.5, f"refined median position error {med:.3f} % of range > 0.5 %")
    print(f"{len(est)} estimates over DDS, {len(pos_err)} refined within 60 m: median position error "
          f"{med:.3f} % of range, median |m| error {statistics.median(mom_err):.3f} %")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", required=True)
    ap.add_argument("--source", required=True)
    ap.add_argument("--domain", type=int, required=True)
    ap.add_argument("--work", required=True)
    opts = ap.parse_args()
    os.makedirs(opts.work, exist_ok=True)
    before = shm_files()
    procs, problems = [], []
    try:
        run(opts, procs)
    except LaunchError as e:
        problems.append(str(e))
    finally:
        # Only this test's domain and the segments its processes mapped (tests run in parallel).
        stop_problems, left = stop_and_clean(procs, before, opts.domain)
        problems += stop_problems
        if left:
            problems.append(f"shared-memory files left behind (removed now): {left}")
    if problems:
        print("FAILED: " + "; ".join(problems))
        sys.exit(1)


if __name__ == "__main__":
    main()
