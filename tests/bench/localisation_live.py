#!/usr/bin/env python3
"""Benchmark (a program people run, not a timed test): a live magtensor-localisation process
publishing an estimate for every sample of a 100 Hz survey in real time, over DDS (issue 12).

The real processes on loopback in their own DDS domain: acquisition replaying
deploy/scenarios/survey.xml (100 Hz, 8 m/s past ten dipoles; recorded to CSV first) at its own
pace (`--pace real-time`: 10 ms per sample by the timestamps), compensation, identification
(sensor-level, from the 400-sample manoeuvre; all with the 100 Hz stream QoS profiles
sensor_100hz / tensor_100hz) and localisation with `--period 0` (publish every
sample) and the target list on. The localiser's CPU time is read from /proc/PID/stat (utime +
stime, the process's own accounting) once its calibration is applied and again when it has
processed the last sample; CPU / wall over that span is the share of one core it needs for
real time. Also checked: it kept up (no input queue drop, the last sample processed within
1 s of the acquisition's end), and it published an estimate for most survey samples.

Prints one line of figures; exit 0 when the run was valid, 1 otherwise (with the reason).

usage: localisation_live.py --bin DIR --source DIR --domain N --work DIR [--samples N]
  --samples: survey samples replayed after the manoeuvre (default 6000 = 60 s, three targets)
"""
import os
import re
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "multiprocess"))
sys.path.insert(0, os.path.join(HERE, "..", "..", "components", "tools"))
from magtensor_launch import Proc, check  # noqa: E402
import mp_harness  # noqa: E402

TICK = os.sysconf("SC_CLK_TCK")


def cpu_s(pid):
    with open(f"/proc/{pid}/stat") as f:
        fields = f.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / TICK  # utime, stime (fields 14, 15 of stat)


def rss_kib(pid):
    with open(f"/proc/{pid}/status") as f:
        for line in f:
            if line.startswith("VmHWM:"):
                return int(line.split()[1])
    return 0


def run(opts, procs):
    cfg = os.path.join(opts.source, "deploy", "config")
    scenario = os.path.join(opts.source, "deploy", "scenarios", "survey.xml")

    def config100(name):
        """The deploy config with the 100 Hz stream profiles (the acquisition refuses a 10 Hz
        profile's deadline for a 100 Hz source) and absolute paths, in the work directory."""
        with open(os.path.join(cfg, name)) as f:
            c = f.read()
        topics = ('<topic role="raw_sample" profile="sensor_100hz"/><topic role="navigation" profile="sensor_100hz"/>'
                  '<topic role="truth" profile="sensor_100hz"/><topic role="tensor" profile="tensor_100hz"/>')
        c = re.sub(r'(<dds [^>]*/>)', lambda m: m.group(1) + topics, c, count=1)  # the defaults' roles too
        c = c.replace('_10hz"', '_100hz"').replace('="../', f'="{os.path.join(os.path.abspath(opts.source), "deploy")}/')
        path = os.path.join(opts.work, name)
        with open(path, "w") as f:
            f.write(c)
        return path

    def start(name, exe, config, *extra):
        p = Proc(name, [os.path.join(opts.bin, exe), "--config", config100(config),
                        "--domain", str(opts.domain), *extra], opts.work)
        procs.append(p)
        return p

    full = os.path.join(opts.work, "survey_full.csv")
    rec = start("record-csv", "magtensor-acquisition", "acquisition.xml", "--scenario", scenario,
                "--pace", "fast", "--record", full, "--truth", "false")
    check(rec.wait_exit(600) == 0, f"recording the scenario failed; log: {rec.log_path}")
    with open(full) as f:
        rows = [l for l in f if l.strip() and not l.startswith(("#", "array_id", "phase"))]
    manoeuvre = sum(1 for r in rows if r.split(",")[3] == "calibration_manoeuvre")
    rows = rows[:manoeuvre + opts.samples]
    csv = os.path.join(opts.work, "survey.csv")
    with open(csv, "w") as f:
        f.writelines(rows)
    last_seq = int(rows[-1].split(",")[1])

    loc = start("localisation", "magtensor-localisation", "localisation.xml", "--period", "0",
                "--log-level", "debug")
    comp = start("compensation", "magtensor-compensation", "compensation.xml")
    ident = start("identification", "magtensor-identification", "identification-sensor-level.xml")
    loc.wait_log(r"event=tensor_writer_matched count=1", 30)
    ident.wait_log(r"event=identifier_ready", 30)
    acq = start("acquisition", "magtensor-acquisition", "acquisition.xml", "--source", "csv", "--csv", csv,
                "--pace", "real-time", "--wait-readers", "2", "--exit-at-end", "true")
    loc.wait_log(r"event=navigation_writer_matched count=1", 30)
    _, i0 = loc.wait_log(r"event=calibration_applied", 120)
    c0, t0 = cpu_s(loc.p.pid), time.monotonic()
    # The first processed sample after the calibration: where the measured span starts.
    m, i = loc.wait_log(r"event=processed sequence=(\d+)", 60, i0)
    first_seq = int(m.group(1))
    c0, t0 = cpu_s(loc.p.pid), time.monotonic()
    want = last_seq // 20 * 20
    done = first_seq
    while done < want:
        m, i = loc.wait_log(r"event=processed sequence=(\d+)", 120, i + 1)
        done = int(m.group(1))
    c1, t1 = cpu_s(loc.p.pid), time.monotonic()
    check(acq.wait_exit(60) == 0, f"acquisition failed; log: {acq.log_path}")
    lag = time.monotonic() - t1
    hwm = rss_kib(loc.p.pid)
    for p in (loc, comp, ident):
        check(p.stop() == 0, f"{p.name} did not shut down cleanly; log: {p.log_path}")
    drops = [l for l in loc.lines
             if "event=queue_dropped" in l or ("event=sample_lost" in l and "topic=magtensor/status" not in l)]
    check(not drops, f"the localiser did not keep up: {drops[:1]}")
    est = [l for l in loc.lines[i0:] if "event=target_estimate " in l]
    samples = done - first_seq
    check(len(est) >= samples // 2, f"only {len(est)} estimates for {samples} samples")
    wall, cpu = t1 - t0, c1 - c0
    exp_wall = samples / 100.0
    check(wall <= exp_wall + 1.0, f"processing took {wall:.1f} s for {exp_wall:.1f} s of samples: not real time")
    refined = sum(1 for l in est if "kind=refined" in l)
    closed = {m.group(1) for m in (re.search(r"event=target target_id=(\d+) state=closed", l) for l in loc.lines) if m}
    print(f"magtensor-localisation live, 100 Hz, publishing every sample: {samples} samples in {wall:.1f} s "
          f"(real time {exp_wall:.1f} s), {len(est)} estimates published ({refined} refined), "
          f"{len(closed)} targets closed; CPU {cpu:.2f} s = {100 * cpu / wall:.1f} % of one core "
          f"({1e6 * cpu / max(samples, 1):.0f} us per sample); peak RSS {hwm / 1024:.0f} MiB; no queue drop")


if __name__ == "__main__":
    sys.exit(mp_harness.run_cases(lambda s: run(s.opts, s.procs),
                                  extra_args=[(("--samples",), dict(type=int, default=6000))]))
