#!/usr/bin/env python3
"""Multi-process test of magtensor-localisation (issue 5) on loopback, run by ctest.

Starts the real processes in their own DDS domain: localisation, compensation, identification
(sensor-level method) and acquisition (reference scenario: manoeuvre first, then the pass).
Waits on log conditions with timeouts, never on sleeps; always stops and reaps the children
and fails on Fast DDS shared-memory files left behind (helpers of
components/tools/magtensor_launch.py, shared with tests/multiprocess).

The scenario is first recorded to a CSV (acquisition --record, before any reader exists), then
fed to the acquisition through a FIFO (stream source, fast pace): the manoeuvre and the first
pass sample (which ends the manoeuvre segment), then — only once the compensator and the
localiser have applied the identifier's calibration — the rest of the pass. A fast replay of
the scenario raced the identification under load (the calibration arrived after the last
tensor: no estimates at all); the FIFO makes the order a condition, not a timing.

Checks: the calibration reaches the localiser, which re-estimates the background from the
manoeuvre's tensors it received before any calibration existed; target estimates are published
at the configured rate (1 s of source time); the refined estimates within 60 m of the target
(estimated range) are within 0.5 % of range of the scenario's dipole (median).

usage: mp_localisation.py --bin DIR --source DIR --domain N --work DIR
"""
import errno
import fcntl
import os
import re
import statistics
import sys
import time
import xml.etree.ElementTree as ET

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "multiprocess"))
sys.path.insert(0, os.path.join(HERE, "..", "..", "components", "tools"))
from magtensor_launch import Proc, check  # noqa: E402
import mp_harness  # noqa: E402


def scenario_dipole(path):
    """The (single) dipole of the scenario file, world frame: position m, moment A·m²."""
    root = ET.parse(path).getroot()
    d = root.find("environment/dipole")
    check(d is not None, f"{path}: no <environment><dipole>")
    pos = [float(v) for v in d.find("position").text.split()]
    mom = [float(v) for v in d.find("moment").text.split()]
    return pos, mom


def open_fifo(path, proc, timeout=30):
    """Opens the FIFO for writing once `proc` opened it for reading (else fails, naming it)."""
    deadline = time.monotonic() + timeout
    while True:
        try:
            fd = os.open(path, os.O_WRONLY | os.O_NONBLOCK)
            # Blocking from now on: a full pipe waits for the acquisition to read.
            fcntl.fcntl(fd, fcntl.F_SETFL, fcntl.fcntl(fd, fcntl.F_GETFL) & ~os.O_NONBLOCK)
            return os.fdopen(fd, "w")
        except OSError as e:
            if e.errno != errno.ENXIO:  # ENXIO: no reader yet
                raise
        check(proc.p.poll() is None, f"{proc.name} exited ({proc.p.returncode}) before opening {path}; log: {proc.log_path}")
        check(time.monotonic() < deadline, f"{proc.name} did not open {path} within {timeout} s; log: {proc.log_path}")
        time.sleep(0.05)  # polls for the reader's open(2); the deadline above bounds it


def feed_paced(feed, rows, loc, chunk=40):
    """Writes rows to the FIFO in chunks, each once the localiser has processed the chunk
    before the previous one (its debug log `processed sequence=S`, every 20th sample): at most
    two chunks in flight, fewer than its input queue holds (100 samples), so a fast replay
    never makes it drop samples however loaded the machine is."""
    done, i = -1, 0
    for start in range(0, len(rows), chunk):
        if start >= 2 * chunk:
            want = int(rows[start - 2 * chunk + chunk - 1].split(",")[1]) // 20 * 20
            while done < want:
                m, i = loc.wait_log(r"event=processed sequence=(\d+)", 120, i)
                done = max(done, int(m.group(1)))
                i += 1
        feed.writelines(rows[start:start + chunk])
        feed.flush()


def record_rows(start, name, csv_path, timeout, *extra):
    """The scenario recorded as CSV by an acquisition (started before any reader exists, so
    nobody receives it): its sample lines and the index of the first one after the manoeuvre."""
    rec = start(name, "magtensor-acquisition", "acquisition.xml", *extra, "--pace", "fast", "--record", csv_path)
    check(rec.wait_exit(timeout) == 0, f"recording the scenario failed; log: {rec.log_path}")
    with open(csv_path) as f:
        rows = [l for l in f if l.strip() and not l.startswith(("#", "array_id", "phase"))]
    phases = [r.split(",")[3] for r in rows]
    first_pass = next((i for i, ph in enumerate(phases) if ph != "calibration_manoeuvre"), None)
    check(first_pass is not None and first_pass >= 100, f"{csv_path}: no manoeuvre followed by a pass")
    return rows, first_pass


def writer_sees(p, topic, who, timeout):
    """Waits for p's writer of magtensor/TOPIC to log its match with the participant named who."""
    p.wait_writer_match(topic, who, timeout)


def run_on_fifo(opts, start, rows, first_pass, acq_timeout):
    """Localisation, compensation and a sensor-level identifier, fed `rows` through a FIFO by a
    stream acquisition: the manoeuvre first, the rest only once the compensator and the
    localiser applied the calibration. Returns the three processes and the localiser's
    calibration_applied match."""
    loc = start("localisation", "magtensor-localisation", "localisation.xml", "--log-level", "debug")
    comp = start("compensation", "magtensor-compensation", "compensation.xml")
    ident = start("identification", "magtensor-identification", "identification-sensor-level.xml")
    loc.wait_log(r"event=tensor_writer_matched count=1", 30)
    ident.wait_log(r"event=identifier_ready", 30)
    # The writer's own side too: the localiser can see the tensor writer before the writer sees
    # it, and a VOLATILE writer sends nothing to a reader it has not matched.
    writer_sees(comp, "tensor", "localisation", 30)
    fifo = os.path.join(opts.work, "samples.fifo")
    if os.path.exists(fifo):
        os.unlink(fifo)
    os.mkfifo(fifo)
    acq = start("acquisition", "magtensor-acquisition", "acquisition.xml", "--source", "stream",
                "--stream", fifo, "--pace", "fast", "--wait-readers", "2", "--exit-at-end", "true")
    feed = open_fifo(fifo, acq)
    try:
        # Nothing is written before the localiser's navigation reader matched (the stream is
        # published as it is read), so it receives every sample.
        loc.wait_log(r"event=navigation_writer_matched count=1", 30)
        writer_sees(acq, "navigation", "localisation", 30)
        feed_paced(feed, rows[:first_pass + 1], loc)
        comp.wait_log(r"event=calibration_applied", 60)
        m, _ = loc.wait_log(r"event=calibration_applied version=(\d+) method=(\S+) history=(\d+) quiet_samples=(\d+)", 60)
        feed_paced(feed, rows[first_pass + 1:], loc)
    finally:
        feed.close()
    check(acq.wait_exit(acq_timeout) == 0, f"acquisition failed; log: {acq.log_path}")
    return loc, comp, ident, m


def starter(opts, procs, configs=None):
    """start(name, exe, config, *extra) for these scripts: the built program with a config of
    deploy/config (or the path `configs` gives for that name) in the test's domain, kept in procs."""
    cfg = os.path.join(opts.source, "deploy", "config")

    def start(name, exe, config, *extra):
        path = (configs or {}).get(config, os.path.join(cfg, config))
        p = Proc(name, [os.path.join(opts.bin, exe), "--config", path, "--domain", str(opts.domain), *extra],
                 opts.work)
        procs.append(p)
        return p
    return start


def run(opts, procs):
    scenario = os.path.join(opts.source, "deploy", "scenarios", "paper.xml")
    start = starter(opts, procs)

    # The scenario as CSV lines (no reader exists yet: nothing is received by anyone).
    rows, first_pass = record_rows(start, "record", os.path.join(opts.work, "paper.csv"), 120)
    loc, comp, ident, m = run_on_fifo(opts, start, rows, first_pass, 120)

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


if __name__ == "__main__":
    sys.exit(mp_harness.run_cases(lambda s: run(s.opts, s.procs)))
