#!/usr/bin/env python3
"""Memory over time on one unbounded stream (issue 8: "memory of every process is flat after
warm-up"; documented, not in the default ctest run, bounded in time).

One long-running acquisition reads a line stream (a FIFO) that never ends while the soak
runs: the reference scenario at --rate-factor x its rate (soak.py's 100 Hz copy, 100 Hz QoS
profiles), recorded once, then sent over and over with continuous sequence numbers and
timestamps at that rate, so every pass brings a new manoeuvre (a new calibration), survey
and target windows. Compensation, the uniform-field identifier, the localiser and
magtensor-record (tensor, calibration, target_estimate, status to JSON-lines files) run
throughout. Every --interval seconds the RSS (VmRSS) of each of the five is sampled.

Reports per process: RSS at the start of the stream, after --warmup seconds, at the end, the
maximum, and the growth rate after warm-up (least-squares slope, MiB per hour). Fails when a
process grows after warm-up by more than --tolerance-mib (default 2 MiB) or when samples were
lost between the acquisition and the compensator.

usage: /work/wt/isolated python3 tests/soak/memory.py --build build [--minutes 10] [--domain 191]
"""
import argparse
import json
import os
import re
import sys
import tempfile
import threading
import time

HERE = os.path.dirname(os.path.abspath(__file__))
SOURCE = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, os.path.join(SOURCE, "components", "tools"))
sys.path.insert(0, HERE)
from magtensor_launch import Proc, check, clean_stale_shm, shm_files, stop_and_clean  # noqa: E402
from soak import fast_copy  # noqa: E402


def rss_kib(pid):
    with open(f"/proc/{pid}/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    return 0


def slope_mib_per_hour(points):
    """Least-squares slope of (t_s, kib) points, in MiB per hour."""
    if len(points) < 2:
        return 0.0
    n = len(points)
    mt = sum(t for t, _ in points) / n
    mv = sum(v for _, v in points) / n
    den = sum((t - mt) ** 2 for t, _ in points)
    return 0.0 if den == 0 else sum((t - mt) * (v - mv) for t, v in points) / den * 3600 / 1024


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default=os.path.join(SOURCE, "build"))
    ap.add_argument("--minutes", type=float, default=10.0)
    ap.add_argument("--rate-factor", type=float, default=10.0)
    ap.add_argument("--domain", type=int, default=191)
    ap.add_argument("--interval", type=float, default=10.0, help="seconds between RSS samples")
    ap.add_argument("--warmup", type=float, default=120.0, help="seconds of stream before 'after warm-up'")
    ap.add_argument("--tolerance-mib", type=float, default=2.0)
    ap.add_argument("--workdir", default=None, help="parent directory of the logs (default: the temp directory)")
    o = ap.parse_args()
    check(o.minutes * 60 > o.warmup + 2 * o.interval, "--minutes must leave time after --warmup")
    out = tempfile.mkdtemp(prefix="magtensor-memory-", dir=os.path.abspath(o.workdir) if o.workdir else None)
    print(clean_stale_shm())
    binp = os.path.join(o.build, "bin")
    scenario, cfg, rate = fast_copy(out, os.path.join(SOURCE, "deploy", "config"), o.rate_factor)
    with open(os.path.join(SOURCE, "deploy", "config", "record.xml")) as f:
        rec = f.read()
    rec = re.sub(r'(<dds [^>]*/>)', lambda m: m.group(1) + '<topic role="tensor" profile="tensor_100hz"/>', rec, count=1)
    rec = rec.replace('qos_file="../qos/', f'qos_file="{SOURCE}/deploy/qos/')
    cfg["record.xml"] = os.path.join(out, "record.xml")
    with open(cfg["record.xml"], "w") as f:
        f.write(rec)
    shm_before = shm_files()
    procs = []
    failures = []
    summary = {}
    stop_feed = threading.Event()
    fed = [0]

    def start(name, exe, config, *extra):
        p = Proc(name, [os.path.join(binp, exe), "--config", config, "--domain", str(o.domain), *extra], out)
        procs.append(p)
        return p

    try:
        # One pass of the scenario as text lines (the acquisition's own --record output).
        one = os.path.join(out, "pass.csv")
        gen = start("generate", "magtensor-acquisition", cfg["acquisition.xml"], "--pace", "fast", "--truth", "false",
                    "--wait-readers", "0", "--exit-at-end", "true", "--record", one)
        check(gen.wait_exit(300) == 0, "recording one pass of the scenario failed")
        procs.remove(gen)
        with open(one) as f:
            rows = [ln.rstrip("\n").split(",") for ln in f if ln[:1].isdigit()]
        check(len(rows) > 100, f"one pass has only {len(rows)} samples")
        period_ns = int(round(1e9 / rate))

        fifo = os.path.join(out, "stream.fifo")
        os.mkfifo(fifo)
        comp = start("compensation", "magtensor-compensation", cfg["compensation.xml"])
        ident = start("identification", "magtensor-identification", cfg["identification-uniform-field.xml"])
        loc = start("localisation", "magtensor-localisation", cfg["localisation.xml"])
        record = start("record", "magtensor-record", cfg["record.xml"], "--out", os.path.join(out, "recording"))
        for p in (comp, ident, loc):
            p.wait_log(r"event=state state=running|event=identifier_ready", 30)
        acq = start("acquisition", "magtensor-acquisition", cfg["acquisition.xml"], "--source", "stream", "--stream",
                    fifo, "--wait-readers", "2", "--exit-at-end", "true")  # compensation, identification

        def feed():
            # Line k: pass row k % len(rows), sequence k, timestamp t0 + k periods, sent when due.
            with open(fifo, "w") as w:
                t0 = time.monotonic()
                ts0 = time.time_ns()
                k = 0
                while not stop_feed.is_set():
                    due = t0 + k / rate
                    d = due - time.monotonic()
                    if d > 0:
                        time.sleep(d)
                    r = list(rows[k % len(rows)])
                    r[1] = str(k)
                    r[2] = str(ts0 + k * period_ns)
                    w.write(",".join(r) + "\n")
                    w.flush()  # one line per sample period, as a live instrument sends them
                    k += 1
                    fed[0] = k

        feeder = threading.Thread(target=feed, daemon=True)
        feeder.start()
        acq.wait_log(r"event=readers_matched", 60)
        watched = {"acquisition": acq, "compensation": comp, "identification": ident, "localisation": loc,
                   "record": record}
        curve = {n: [] for n in watched}
        t0 = time.monotonic()
        end = t0 + o.minutes * 60
        while time.monotonic() < end:
            t = time.monotonic() - t0
            for n, p in watched.items():
                check(p.p.poll() is None, f"{n} exited ({p.p.returncode}) during the soak; log: {p.log_path}")
                curve[n].append((round(t, 1), rss_kib(p.p.pid)))
            time.sleep(min(o.interval, max(0.0, end - time.monotonic())))
        for n, p in watched.items():
            curve[n].append((round(time.monotonic() - t0, 1), rss_kib(p.p.pid)))
        elapsed = time.monotonic() - t0
        stop_feed.set()
        feeder.join(10)
        rc = acq.wait_exit(60)  # end of the stream: the acquisition drains and exits
        check(rc == 0, f"acquisition exited {rc}")
        m, _ = acq.wait_log(r"event=source_exhausted published=(\d+) rejected=(\d+)", 5)
        published, rejected_acq = int(m.group(1)), int(m.group(2))
        for p in (comp, ident, loc, record):
            check(p.stop(30) == 0, f"{p.name} did not stop cleanly")
        m, _ = comp.wait_log(r"event=compensation_stopped received=(\d+) published=(\d+) rejected=(\d+)", 5)
        received, out_n, rejected = (int(x) for x in m.groups())
        calibrations = sum(1 for ln in ident.lines if "event=calibration_published" in ln)
        procs_summary = {}
        for n, pts in curve.items():
            warm = [pt for pt in pts if pt[0] >= o.warmup]
            first_warm = warm[0][1]
            procs_summary[n] = {
                "rss_start_MiB": round(pts[0][1] / 1024, 1),
                "rss_after_warmup_MiB": round(first_warm / 1024, 1),
                "rss_end_MiB": round(pts[-1][1] / 1024, 1),
                "rss_max_MiB": round(max(v for _, v in pts) / 1024, 1),
                "growth_after_warmup_MiB": round((pts[-1][1] - first_warm) / 1024, 2),
                "slope_after_warmup_MiB_per_h": round(slope_mib_per_hour(warm), 2),
                "curve_t_s_MiB": [(t, round(v / 1024, 1)) for t, v in pts],
            }
            if (max(v for _, v in warm) - first_warm) / 1024 > o.tolerance_mib:
                failures.append(f"{n} grew {(max(v for _, v in warm) - first_warm) / 1024:.1f} MiB after warm-up")
        summary = {
            "minutes": round(elapsed / 60, 2), "rate_hz": rate, "warmup_s": o.warmup, "interval_s": o.interval,
            "lines_fed": fed[0], "passes": round(fed[0] / len(rows), 1), "samples_in": published,
            "acquisition_rejected": rejected_acq, "compensator_received": received, "tensors_out": out_n,
            "compensator_rejected": rejected, "lost": published - received,
            "calibrations_published": calibrations,
            "load_average_end": open("/proc/loadavg").read().split()[0],
            "processes": procs_summary,
        }
        if summary["lost"] != 0:
            failures.append(f"{summary['lost']} samples lost between acquisition and compensation")
    except Exception as e:  # noqa: BLE001
        failures.append(str(e))
    stop_feed.set()
    failures += stop_and_clean(procs, shm_before, o.domain)[0]
    print(json.dumps(summary, indent=1))
    print(f"logs: {out}")
    for f in failures:
        print("FAILED:", f)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
