#!/usr/bin/env python3
"""Soak (issue 10; documented, not in the default ctest run, bounded in time): the pipeline at
10x the scenario rate (paper.xml at 100 Hz instead of 10 Hz, sensor_100hz/tensor_100hz QoS
profiles) for --minutes, acquisition runs back to back (each run: manoeuvre -> calibration ->
pass), a compensator, a uniform-field identifier and a localiser running throughout.

Reports samples in (acquisition published), out (compensator published), rejected, lost
(in - compensator received; must be 0) and each long-running process's RSS (after the first
minute, at the end, and after every run with the localiser's history/quiet-sample fill) and CPU.
Fails if any process grows by more than 1 MB after warm-up (the run after the localiser's
bounded history, history_samples, is full).

usage: /work/wt/isolated python3 tests/soak/soak.py --build build [--minutes 10] [--domain 80]
"""
import argparse
import json
import os
import re
import sys
import tempfile
import time

SOURCE = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(SOURCE, "components", "tools"))
from magtensor_launch import Proc, check, clean_stale_shm, shm_files, stop_and_clean  # noqa: E402

TICK = os.sysconf("SC_CLK_TCK")


def proc_stats(pid):
    with open(f"/proc/{pid}/stat") as f:
        fields = f.read().rsplit(")", 1)[1].split()
    cpu_s = (int(fields[11]) + int(fields[12])) / TICK
    rss_kb = 0
    with open(f"/proc/{pid}/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                rss_kb = int(line.split()[1])
    return cpu_s, rss_kb


def fast_copy(out, cfg_dir, rate_factor):
    """Scenario at rate_factor x its rate, and configs using the 100 Hz stream profiles."""
    with open(os.path.join(SOURCE, "deploy", "scenarios", "paper.xml")) as f:
        text = f.read()
    m = re.search(r'<sample_rate unit="Hz">([0-9.]+)</sample_rate>', text)
    rate = float(m.group(1)) * rate_factor
    text = text.replace(m.group(0), f'<sample_rate unit="Hz">{rate:g}</sample_rate>')
    scenario = os.path.join(out, "soak-scenario.xml")
    with open(scenario, "w") as f:
        f.write(text)
    topics = ('<topic role="raw_sample" profile="sensor_100hz"/><topic role="navigation" profile="sensor_100hz"/>'
              '<topic role="truth" profile="sensor_100hz"/><topic role="tensor" profile="tensor_100hz"/>')
    configs = {}
    for name in ("acquisition.xml", "compensation.xml", "identification-uniform-field.xml", "localisation.xml"):
        with open(os.path.join(cfg_dir, name)) as f:
            c = f.read()
        c = re.sub(r'(<dds [^>]*/>)', lambda mm: mm.group(1) + topics, c, count=1)
        c = c.replace('qos_file="../qos/', f'qos_file="{SOURCE}/deploy/qos/')
        c = c.replace('_10hz"', '_100hz"')  # the configs' own <topic> elements come later and win
        c = re.sub(r'scenario="[^"]*"', f'scenario="{scenario}"', c)
        p = os.path.join(out, name)
        with open(p, "w") as f:
            f.write(c)
        configs[name] = p
    return scenario, configs, rate


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default=os.path.join(SOURCE, "build"))
    ap.add_argument("--minutes", type=float, default=10.0)
    ap.add_argument("--rate-factor", type=float, default=10.0)
    ap.add_argument("--domain", type=int, default=80)
    o = ap.parse_args()
    out = tempfile.mkdtemp(prefix="magtensor-soak-")
    print(clean_stale_shm())
    binp = os.path.join(o.build, "bin")
    scenario, cfg, rate = fast_copy(out, os.path.join(SOURCE, "deploy", "config"), o.rate_factor)
    shm_before = shm_files()
    procs = []

    def start(name, exe, config, *extra):
        p = Proc(name, [os.path.join(binp, exe), "--config", config, "--domain", str(o.domain), *extra], out)
        procs.append(p)
        return p

    failures = []
    summary = {}
    try:
        comp = start("compensation", "magtensor-compensation", cfg["compensation.xml"])
        ident = start("identification", "magtensor-identification", cfg["identification-uniform-field.xml"])
        loc = start("localisation", "magtensor-localisation", cfg["localisation.xml"])
        for p in (comp, ident, loc):
            p.wait_log(r"event=state state=running|event=identifier_ready", 30)
        long_running = {"compensation": comp, "identification": ident, "localisation": loc}
        t0 = time.monotonic()
        end = t0 + o.minutes * 60
        warm = None
        runs = published = rejected_acq = 0
        timeline = []  # after every run: minutes, RSS MB per process, localiser's buffer fill
        while time.monotonic() < end:
            acq = start(f"acquisition-{runs}", "magtensor-acquisition", cfg["acquisition.xml"], "--pace", "real-time",
                        "--wait-readers", "3", "--truth", "false")
            rc = acq.wait_exit(600)
            check(rc == 0, f"acquisition run {runs} exited {rc}")
            m, _ = acq.wait_log(r"event=source_exhausted published=(\d+) rejected=(\d+)", 5)
            published += int(m.group(1))
            rejected_acq += int(m.group(2))
            procs.remove(acq)
            runs += 1
            if warm is None and time.monotonic() - t0 >= 60:
                warm = {n: proc_stats(p.p.pid) for n, p in long_running.items()}
            point = {"min": round((time.monotonic() - t0) / 60, 2)}
            point.update({n: round(proc_stats(p.p.pid)[1] / 1024, 1) for n, p in long_running.items()})
            fill = [l for l in loc.lines if "event=calibration_applied" in l]
            if fill:
                m = re.search(r"history=(\d+) quiet_samples=(\d+)", fill[-1])
                if m:
                    point["loc_history"], point["loc_quiet"] = int(m.group(1)), int(m.group(2))
            timeline.append(point)
        elapsed = time.monotonic() - t0
        final = {n: proc_stats(p.p.pid) for n, p in long_running.items()}
        warm = warm or final
        for p in long_running.values():
            check(p.stop(30) == 0, f"{p.name} did not stop cleanly")
        m, _ = comp.wait_log(r"event=compensation_stopped received=(\d+) published=(\d+) rejected=(\d+)", 5)
        received, out_n, rejected = (int(x) for x in m.groups())
        summary = {
            "minutes": round(elapsed / 60, 2), "rate_hz": rate, "acquisition_runs": runs,
            "samples_in": published, "acquisition_rejected": rejected_acq, "tensors_out": out_n,
            "compensator_rejected": rejected, "lost": published - received,
            "processes": {n: {"rss_after_1_min_MB": round(warm[n][1] / 1024, 1),
                              "rss_end_MB": round(final[n][1] / 1024, 1),
                              "cpu_percent": round(100 * final[n][0] / elapsed, 1)} for n in final},
            # RSS over the second half of the run (bounded buffers such as the localiser's
            # history_samples and quiet samples fill during the first minutes).
            "rss_second_half_MB": {n: [min(p[n] for p in timeline[len(timeline) // 2:]),
                                       max(p[n] for p in timeline[len(timeline) // 2:])] for n in final}
            if timeline else {},
            "timeline": timeline,
        }
        # Flat after warm-up: once the localiser's bounded history is full (plus one run), no
        # process may grow by more than 1 MB to the end.
        full = [i for i, p in enumerate(timeline) if p.get("loc_history", 0) >= max(q.get("loc_history", 0) for q in timeline)]
        if full and full[0] + 1 < len(timeline):
            w = timeline[full[0] + 1]
            summary["warm_at_min"] = w["min"]
            for n in final:
                grew = timeline[-1][n] - w[n]
                summary["processes"][n]["rss_growth_after_warm_MB"] = round(grew, 1)
                if grew > 1.0:
                    failures.append(f"{n} RSS grew {grew:.1f} MB after warm-up ({w[n]} -> {timeline[-1][n]} MB)")
        else:
            failures.append("run too short to see the localiser's history fill (use --minutes 10)")
        if summary["lost"] != 0:
            failures.append(f"{summary['lost']} samples lost")
    except Exception as e:  # noqa: BLE001
        failures.append(str(e))
    failures += stop_and_clean(procs, shm_before, o.domain)[0]
    print(json.dumps(summary, indent=1))
    print(f"logs: {out}")
    for f in failures:
        print("FAILED:", f)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
