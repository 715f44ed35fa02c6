#!/usr/bin/env python3
"""magtensor multi-process demo on the reference scenario (deploy/scenarios/paper.xml).

One compensator runs throughout. For each identification method an identifier process is
started with that method's config (deploy/config/identification-METHOD.xml) and the vehicle
does two runs of the scenario (manoeuvre first, then the target pass):
  1. calibration run: the identifier collects the tagged segments and publishes a calibration;
     once the compensator has applied it the identifier is stopped;
  2. survey run: the tensors compensated with that calibration are recorded from DDS and scored
     (METHOD §7) by magtensor-recorder, which also recomputes them offline to check they equal
     what compensatedTensor() gives for the same samples.
The next method's identifier then takes over, without restarting the compensator. Last, when
magtensor-localisation is built, a fresh compensator and localiser watch one more run
(sensor-level identification from its manoeuvre) and the target estimates are recorded from DDS. Ends by itself; prints the identification results, the compensation figures
measured from the tensors that crossed DDS, and where the recorded data went.

usage: deploy/demo.py [--build DIR] [--methods m1,m2,...] [--pace fast|real-time] [--domain N] [--out DIR]
"""
import argparse
import os
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
SOURCE = os.path.dirname(HERE)
sys.path.insert(0, os.path.join(SOURCE, "components", "tools"))
from magtensor_launch import (LaunchError, Proc, check, clean_stale_shm, safe_output_dir,  # noqa: E402
                              shm_files, stop_and_clean)

ALL_METHODS = ["seed-constraints", "uniform-field", "joint", "sensor-level", "reference-magnetometer", "ga"]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default=os.path.join(SOURCE, "build"), help="build directory (default: build)")
    ap.add_argument("--methods", default=",".join(ALL_METHODS))
    ap.add_argument("--pace", default="fast", choices=["fast", "real-time"],
                    help="fast: as fast as the readers acknowledge; real-time: at the scenario rate (65 s a run)")
    ap.add_argument("--domain", type=int, default=42)
    ap.add_argument("--out", default=None, help="output folder (default: a fresh /tmp/magtensor-demo-XXXX)")
    o = ap.parse_args()
    bin_dir = os.path.join(o.build, "bin")
    cfg = os.path.join(SOURCE, "deploy", "config")
    scenario = os.path.join(SOURCE, "deploy", "scenarios", "paper.xml")
    o.out = safe_output_dir(o.out, "magtensor-demo-")
    print(clean_stale_shm())
    methods = [m for m in o.methods.split(",") if m]
    run_timeout = 30 if o.pace == "fast" else 120
    shm_before = shm_files()
    procs = []
    t0 = time.monotonic()

    def start(name, exe, config, *extra):
        p = Proc(name, [os.path.join(bin_dir, exe), "--config", os.path.join(cfg, config),
                        "--domain", str(o.domain), *extra], o.out)
        procs.append(p)
        return p

    def writer_sees(p, topic, who, start=0):
        return p.wait_writer_match(topic, who, 20, start)

    def acquisition(name, readers, *extra):
        # readers: --wait-readers per topic; magtensor-record's raw-sample and truth readers are
        # counted too (the recording and the report need every sample).
        a = start(name, "magtensor-acquisition", "acquisition.xml", "--pace", o.pace, "--wait-readers",
                  readers, *extra)
        check(a.wait_exit(run_timeout) == 0, f"{name} failed; log {a.log_path}")

    results = []
    failures = []
    loc_result = None
    report_index = None
    recording = None
    try:
        print(f"magtensor demo: scenario {scenario}, domain {o.domain}, pace {o.pace}")
        # The whole demo is also recorded topic by topic (magtensor-record) and reported on at
        # the end (magtensor-report: figures + index.html).
        recording = os.path.join(o.out, "recording")
        bag = start("record", "magtensor-record", "record.xml", "--out", recording,
                    "--topics", "raw_sample,tensor,truth,calibration,target_estimate,target,status")
        bag.wait_log(r"event=record_started", 20)
        comp_pace = ("--pace", o.pace)  # fast: bounded waits for the tensor readers (components/README.md)
        comp = start("compensation", "magtensor-compensation", "compensation.xml", *comp_pace)
        comp.wait_log(r"event=state state=running", 20)
        writer_sees(comp, "tensor", "record")
        applied_from = 0
        version = 0
        for method in methods:
            ident = start(f"identification-{method}", "magtensor-identification", f"identification-{method}.xml")
            ident.wait_log(r"event=identifier_ready", 20)
            print(f"\n[{time.monotonic() - t0:5.1f} s] {method}: calibration run")
            # compensator, identifier, record (no truth in a calibration run)
            acquisition(f"acquisition-{method}-calibration", "raw_sample=3", "--truth", "false")
            m, _ = ident.wait_log(r"event=(calibration_published version=(\d+)|identification_failed)", 60)
            if m.group(2) is None:
                line = ident.lines[-1]
                print(f"  identification failed: {line}")
                failures.append(method)
                check(ident.stop() == 0, f"{ident.name} did not stop cleanly")
                continue
            version = int(m.group(2))
            m, applied_from = comp.wait_log(rf"event=calibration_applied version={version} ", 20, applied_from)
            mark = len(comp.lines)
            rec = start(f"recorder-{method}", "magtensor-recorder", "recorder.xml", "--scenario", scenario,
                        "--min-version", str(version), "--timeout-ms", str(run_timeout * 1000),
                        "--out", os.path.join(o.out, f"tensors-{method}.csv"))
            rec.wait_log(r"event=tensor_writer_matched", 20)
            writer_sees(comp, "tensor", "recorder", mark)
            rec.wait_log(rf"event=calibration_received version={version} ", 20)
            # Identification done: stop the identifier so that the survey run is not used to
            # identify again; the compensator keeps the calibration it applied.
            check(ident.stop() == 0, f"{ident.name} did not stop cleanly")
            print(f"[{time.monotonic() - t0:5.1f} s] {method}: survey run with calibration version {version}")
            acquisition(f"acquisition-{method}-survey", "raw_sample=2,truth=1", "--record", os.path.join(o.out, f"raw-{method}.csv"))
            check(rec.wait_exit(run_timeout) == 0, f"recorder for {method} did not get every tensor; log {rec.log_path}")
            j = rec.json()
            cal = next(c for c in j["calibrations"] if c["version"] == version)
            results.append((method, cal, j))
            d = j["score"]["dds"]
            print(f"  rank {cal['rank']}/{cal['parameter_count']} ({cal['undetermined']} undetermined), "
                  f"{cal['samples_used']} samples, {cal['solver_status']}, {cal['wall_ms']:.1f} ms")
            print(f"  residual {d['residual_percent']:.3f} % of the uncompensated error, "
                  f"eq. (32) {d['compensated_eq32_percent']:.2f} %, {d['samples']} tensors from DDS")
        if os.path.exists(os.path.join(bin_dir, "magtensor-localisation")):
            # Localisation run: fresh compensator and localiser (the localiser learns the background
            # from the manoeuvre's tensors before any calibration, like a vehicle starting a
            # mission) while a sensor-level identifier calibrates from that manoeuvre; the target
            # estimates made during the pass are recorded from DDS.
            print(f"\n[{time.monotonic() - t0:5.1f} s] localisation run (fresh compensator and localiser, "
                  f"sensor-level identifier): manoeuvre, then the pass")
            check(comp.stop() == 0, "compensation did not stop cleanly")
            comp = start("compensation-localisation-run", "magtensor-compensation", "compensation.xml", *comp_pace)
            comp.wait_log(r"event=state state=running", 20)
            writer_sees(comp, "tensor", "record")
            loc = start("localisation", "magtensor-localisation", "localisation.xml")
            loc.wait_log(r"event=tensor_writer_matched", 30)
            writer_sees(comp, "tensor", "localisation")
            ident = start("identification-localisation-run", "magtensor-identification",
                          "identification-sensor-level.xml", "--name", "identification-sensor-level-2")
            ident.wait_log(r"event=identifier_ready", 20)
            rec = start("recorder-localisation", "magtensor-recorder", "recorder.xml", "--scenario", scenario,
                        "--timeout-ms", str(run_timeout * 1000), "--linger-ms", "2000",
                        "--out", os.path.join(o.out, "tensors-localisation-run.csv"))
            rec.wait_log(r"event=tensor_writer_matched", 20)
            writer_sees(comp, "tensor", "recorder")
            # raw: compensator, identifier, record; navigation: identifier, localiser; truth: record
            acquisition("acquisition-localisation-run", "raw_sample=3,navigation=2,truth=1")
            check(rec.wait_exit(run_timeout) == 0, f"localisation-run recorder failed; log {rec.log_path}")
            loc_result = rec.json().get("localisation")
            check(ident.stop() == 0, f"{ident.name} did not stop cleanly")
            check(loc.stop() == 0, "localisation did not stop cleanly")
        check(comp.stop() == 0, "compensation did not stop cleanly")
        check(bag.stop() == 0, f"magtensor-record did not stop cleanly; log {bag.log_path}")
        rep = Proc("report", [os.path.join(bin_dir, "magtensor-report"), recording], o.out)
        procs.append(rep)
        check(rep.wait_exit(180) == 0, f"magtensor-report failed; log {rep.log_path}")
        report_index = os.path.join(recording, "report", "index.html")
    except LaunchError as e:
        failures.append(str(e))
    finally:
        failures += stop_and_clean(procs, shm_before, o.domain)[0]

    print("\nCompensation measured from the tensors that crossed DDS (reference scenario, "
          "200 scored samples, against G_ideal, METHOD §7):")
    hdr = f"{'method':<24}{'rank':>8}{'RMS before':>12}{'RMS after':>11}{'residual %':>12}{'eq.32 %':>9}" \
          f"{'ident ms':>10}{'|DDS-offline|':>15}"
    print(hdr)
    print("-" * len(hdr))
    for method, cal, j in results:
        d = j["score"]["dds"]
        off = j["score"]["offline"]
        agree = abs(d["residual_percent"] - off["residual_percent"])
        print(f"{method:<24}{str(cal['rank']) + '/' + str(cal['parameter_count']):>8}"
              f"{d['rms_before_nT_per_m']:>12.2f}{d['rms_after_nT_per_m']:>11.3f}{d['residual_percent']:>12.3f}"
              f"{d['compensated_eq32_percent']:>9.2f}{cal['wall_ms']:>10.1f}"
              f"{j['verify']['max_abs_diff_compensated_nT_per_m']:>15.2g}")
    print("(RMS in nT/m; |DDS-offline| = largest difference between a DDS tensor and compensatedTensor() "
          "recomputed offline for the same sample and calibration)")
    if loc_result and loc_result["estimates"]:
        pe, me = loc_result["median_position_error_percent_of_range"], loc_result["median_moment_error_percent"]
        print(f"\nLocalisation (magtensor-localisation, target estimates recorded from DDS during the pass): "
              f"{loc_result['estimates']} estimates, {loc_result['within_60m']} within 60 m of the target; "
              f"median position error {'-' if pe is None else format(pe, '.3f')} % of range, "
              f"median |m| error {'-' if me is None else format(me, '.2f')} %")
    elif loc_result is not None:
        print("\nLocalisation: magtensor-localisation published no target estimate during the localisation run "
              f"(log: {o.out}/localisation.log).")
    else:
        print("\nLocalisation: no magtensor-localisation in this build.")
    if report_index:
        print(f"\nRecording of every run: {recording}/ROLE.jsonl (magtensor-record; replay with magtensor-replay); "
              f"report: {report_index}")
    print(f"\nRecorded data: {o.out}/tensors-METHOD.csv (tensors from DDS), raw-METHOD.csv (raw samples, "
          f"replayable with magtensor-acquisition --source csv), *.log (structured logs of every process)")
    print(f"Finished in {time.monotonic() - t0:.1f} s.")
    if failures:
        print("FAILED:", "; ".join(failures))
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
