#!/usr/bin/env python3
"""Interoperability of the suite with Eclipse Cyclone DDS 0.10 (tests/interop/cyclone_peer.c,
built from the same IDL with idlc), on loopback, in the test's own DDS domain.

The Fast DDS processes use the interop participant profile (UDPv4 on 127.0.0.1, initial peer
127.0.0.1, no shared memory); the Cyclone program uses deploy/cyclonedds/loopback.xml
(AllowMulticast false, peer 127.0.0.1). Everything waits on conditions with timeouts and the
processes and shared-memory files are cleaned up even on failure (magtensor_launch.py).

  cyclone_subscribes  Cyclone reads tensors, calibration, target estimates and status from a
                      running pipeline (a calibration run, then the recorded run): every value
                      equals what magtensor-record (Fast DDS) saw, every tensor compensated;
                      a late-joining Cyclone reader gets the current calibration within 1 s.
  cyclone_publishes   Cyclone publishes raw samples and navigation of a recorded run; the
                      compensator's tensors equal those of a Fast DDS replay of the same file.
  cyclone_requests    Cyclone's calibration requests delimit a manoeuvre and the identifier
                      identifies on them.

usage: interop_test.py CASE --bin DIR --source DIR --domain N --work DIR
"""
import json
import os
import re
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "multiprocess"))
sys.path.insert(0, os.path.join(HERE, "..", "..", "components", "tools"))
from magtensor_launch import LaunchError, Proc, check  # noqa: E402
import mp_harness  # noqa: E402

INTEROP = "magtensor_participant_interop"


class Session(mp_harness.Session):
    """mp_harness.Session with the interop participant profile and the Cyclone peer."""

    def __init__(self, o):
        super().__init__(o)
        os.environ["CYCLONEDDS_URI"] = "file://" + os.path.join(o.source, "deploy", "cyclonedds", "loopback.xml")

    def start(self, name, exe, config, *extra):
        return super().start(name, exe, config, "--participant-profile", INTEROP, *extra)

    def cyclone(self, name, *args):
        return self.add(Proc(name, [os.path.join(self.o.bin, "magtensor-cyclone-peer"), args[0],
                                    str(self.o.domain), *args[1:]], self.o.work))

    def setup(self):
        # The isolation foreign_participants() checks rests on this (tests/interop/CMakeLists.txt).
        lo, hi = ephemeral_ports()
        first, last = 7400 + 250 * int(self.o.domain), 7400 + 250 * int(self.o.domain) + 249
        check(last < lo or first > hi, f"domain {self.o.domain} uses UDP ports {first}-{last}, inside this host's "
              f"ephemeral port range {lo}-{hi} (net.ipv4.ip_local_port_range): another process's ephemeral "
              "socket could receive this domain's discovery; use a domain id whose ports lie outside it")

    def cleanup(self):
        # Checked after every case, passed or failed: a participant from outside the test (seen
        # once: another test's Cyclone process bridged two domains, tests/interop/CMakeLists.txt)
        # explains whatever else went wrong, so it is named, not left to a wrong count elsewhere.
        problems = foreign_participants(self.procs)
        return problems + super().cleanup()


# RTPS vendor ids at the start of a GUID prefix: 01.0f eProsima Fast DDS, 01.10 Eclipse Cyclone.
VENDORS = {"01.0f": "Fast DDS", "01.10": "Cyclone DDS"}


def foreign_participants(procs):
    """Problems if the Fast DDS processes' logs name more remote participants of a vendor than
    the test started processes of that vendor (each process has one participant)."""
    started = {"Fast DDS": 0, "Cyclone DDS": 0}
    seen = {"Fast DDS": set(), "Cyclone DDS": set()}
    for p in procs:
        exe = os.path.basename(p.args[0])
        started["Cyclone DDS" if "cyclone" in exe else "Fast DDS"] += 1
        for line in list(p.lines):
            for m in re.finditer(r'remote="?((01\.0f|01\.10)(\.[0-9a-f]{2}){10})', line):
                seen[VENDORS[m.group(2)]].add(m.group(1))
    return [f"{len(seen[v])} {v} participants appear in this test's logs, but it started only {started[v]} "
            f"{v} processes: participants from outside the test's domain joined it ({sorted(seen[v])})"
            for v in seen if len(seen[v]) > started[v]]


def ephemeral_ports():
    with open("/proc/sys/net/ipv4/ip_local_port_range") as f:
        lo, hi = f.read().split()
    return int(lo), int(hi)


def calibrations_published(ident):
    """Versions the identifier logged as published, in order."""
    return [int(m.group(1)) for m in (re.search(r"event=calibration_published version=(\d+) ", l)
                                      for l in list(ident.lines)) if m]


def ok(p, rc):
    check(rc == 0, f"{p.name} exited with {rc}; log: {p.log_path}")


def read_jsonl(path):
    """(header, [samples]) of a magtensor-record file (or the Cyclone peer's, same format)."""
    with open(path) as f:
        lines = f.read().splitlines()
    check(lines, f"{path} is empty")
    return json.loads(lines[0]), [json.loads(l)["sample"] for l in lines[1:] if l]


def count_lines(path):
    try:
        with open(path) as f:
            return sum(1 for _ in f) - 1
    except OSError:
        return 0


def wait_until(what, cond, timeout):
    deadline = time.monotonic() + timeout
    while not cond():
        if time.monotonic() > deadline:
            raise LaunchError(f"timed out after {timeout} s waiting for {what}")
        time.sleep(0.1)


def case_cyclone_subscribes(s):
    fast_dir = os.path.join(s.o.work, "fastdds")
    cyc_dir = os.path.join(s.o.work, "cyclone")
    os.makedirs(cyc_dir, exist_ok=True)
    comp = s.start("compensation", "magtensor-compensation", "compensation.xml")
    ident = s.start("identification", "magtensor-identification", "identification-sensor-level.xml")
    comp.wait_log(r"event=state state=running", 30)
    ident.wait_log(r"event=identifier_ready", 30)
    # Calibration run first, and the recorded run only once the calibration is applied: in one
    # fast run the calibration (Ipopt, 0.1-0.9 s here) may come after the last tensor. The
    # recorded run replays the same samples tagged "survey", so nothing identifies again.
    run_csv = os.path.join(s.o.work, "run.csv")
    a1 = s.acquisition("acquisition-calibrate", "--truth", "false", "--record", run_csv,
                       "--wait-readers", "raw_sample=2,navigation=1")
    ok(a1, a1.wait_exit(120))
    version = ident.wait_log(r"event=calibration_published version=(\d+) ", 60)[0].group(1)
    comp.wait_log(rf"event=calibration_applied version={version} ", 30)
    survey_csv = os.path.join(s.o.work, "survey.csv")
    with open(run_csv) as f, open(survey_csv, "w") as out:
        for line in f.read().splitlines():
            cols = line.split(",")
            if line and not line.startswith("#") and not line.startswith("array_id"):
                cols[3] = "survey"
            out.write(",".join(cols) + "\n")
    # The recorded run: the localiser (its background from this run's quiet manoeuvre), the
    # Fast DDS recorder and the Cyclone subscriber, every match made on both sides first (a
    # VOLATILE reader gets only what is written after the writer matched it).
    loc = s.start("localisation", "magtensor-localisation", "localisation.xml")
    rec = s.start("record", "magtensor-record", "record.xml", "--out", fast_dir,
                  "--topics", "tensor,calibration,target_estimate,target,status")
    cyc = s.cyclone("cyclone-sub", "sub", cyc_dir, "650", "3600", "300")
    loc.wait_log(rf"event=calibration_applied version={version} ", 30)
    loc.wait_log(r"event=tensor_writer_matched", 30)
    rec.wait_log(r"event=matched topic=tensor writers=1", 30)
    cyc.wait_log(r"event=tensor_writer_matched", 30)
    comp.wait_log(r"event=endpoint_matched topic=magtensor/tensor side=writer readers=3 ", 30)  # localiser, recorder, Cyclone
    loc.wait_log(r"event=endpoint_matched topic=magtensor/target_estimate side=writer readers=2 ", 30)  # recorder, Cyclone
    loc.wait_log(r"event=endpoint_matched topic=magtensor/target side=writer readers=2 ", 30)  # recorder, Cyclone
    acq = s.acquisition("acquisition", "--source", "csv", "--csv", survey_csv,
                        "--wait-readers", "raw_sample=2,navigation=2")
    ok(acq, acq.wait_exit(120))
    # The pass ends at sequence 649: the localiser's estimate of its last second closes the run.
    loc.wait_log(r"event=target_estimate .* last_sequence=6[4-9]\d", 60)
    n_est = sum(1 for l in loc.lines if "event=target_estimate " in l)
    for d in (fast_dir, cyc_dir):
        wait_until(f"650 tensors and {n_est} estimates in {d}",
                   lambda: count_lines(os.path.join(d, "tensor.jsonl")) >= 650
                   and count_lines(os.path.join(d, "target_estimate.jsonl")) >= n_est, 60)

    # The recorded run is tagged survey: the identifier must not have identified again.
    published = calibrations_published(ident)
    check(published == [int(version)], f"the identifier published {len(published)} calibrations {published}, "
          f"expected only {version} of the calibration run")
    # Late joiners: the identifier still holds the current calibration (TRANSIENT_LOCAL), i.e.
    # the last it published before the reader joined. The process first waits until it has
    # discovered the identifier (discovery_ms: 13 ms - 2 s here, not asserted: up to 15 s
    # allowed), then times its calibration reader from creation (ms, asserted <= 1 s below).
    ms, disc = [], []
    for i in range(3):
        before = calibrations_published(ident)
        late = s.cyclone(f"cyclone-late-{i}", "late", "15", "identification-sensor-level")
        ok(late, late.wait_exit(45))
        j = json.loads(late.stdout.strip().splitlines()[-1])
        ms.append(j["ms"])
        disc.append(j["discovery_ms"])
        check(calibrations_published(ident) == before,
              f"the identifier published a calibration while late reader {i} joined: {calibrations_published(ident)}")
        check(j["version"] == before[-1] and j["method"] == "sensor-level",
              f"late reader {i} got {j}, the identifier's current calibration is version {before[-1]} (sensor-level)")
    # The localiser first: at shutdown it closes the open anomaly and writes the CLOSED target
    # (and waits for its readers' acknowledgments), which both recorders must then hold.
    ok(loc, loc.stop(15))
    for p in (rec, cyc):
        ok(p, p.stop(15))

    report = []
    for role in ("tensor", "calibration", "target_estimate"):
        hf, fast = read_jsonl(os.path.join(fast_dir, role + ".jsonl"))
        hc, cyc_s = read_jsonl(os.path.join(cyc_dir, role + ".jsonl"))
        check(hf["type"] == hc["type"], f"{role}: type names differ: {hf['type']} vs {hc['type']}")
        check(len(fast) > 0, f"{role}: nothing recorded by magtensor-record")
        check(len(cyc_s) == len(fast), f"{role}: Cyclone received {len(cyc_s)}, magtensor-record {len(fast)}")
        diffs = [(a, b) for a, b in zip(fast, cyc_s) if a != b]
        check(not diffs, f"{role}: {len(diffs)} of {len(fast)} samples differ; first: {diffs[:1]}")
        report.append(f"{role} {len(cyc_s)}/{len(fast)} equal")
    tensors = read_jsonl(os.path.join(cyc_dir, "tensor.jsonl"))[1]
    seqs = sorted(t["sequence_number"] for t in tensors)
    check(seqs == list(range(650)), "Cyclone's tensors are not sequences 0..649 exactly once")
    check(all(t["compensated_valid"] and t["calibration_version"] == int(version) for t in tensors),
          f"not every tensor of the recorded run was compensated with calibration {version}")
    ests = read_jsonl(os.path.join(cyc_dir, "target_estimate.jsonl"))[1]
    check(len(ests) == n_est, f"Cyclone has {len(ests)} target estimates, the localiser logged {n_est}")
    # Status: KEEP_LAST 1 readers keep only the newest of a burst, so each side may lack a few
    # samples the other has; every sample both have must be identical.
    fs = {(x["component_name"], x["timestamp_ns"]): x for x in read_jsonl(os.path.join(fast_dir, "status.jsonl"))[1]}
    cs = {(x["component_name"], x["timestamp_ns"]): x for x in read_jsonl(os.path.join(cyc_dir, "status.jsonl"))[1]}
    common = set(fs) & set(cs)
    check(all(fs[k] == cs[k] for k in common), "status samples with the same key and timestamp differ")
    names = {k[0] for k in common}
    check({"compensation", "identification-sensor-level", "localisation", "acquisition"} <= names,
          f"status of every component expected on both sides, common: {sorted(names)}")
    # Target list (keyed by array_id + target_id, KEEP_LAST 1 per instance): as for status,
    # each side may have coalesced a different update; what both have must be identical.
    ft = {(x["target_id"], x["update_timestamp_ns"]): x for x in read_jsonl(os.path.join(fast_dir, "target.jsonl"))[1]}
    ct = {(x["target_id"], x["update_timestamp_ns"]): x for x in read_jsonl(os.path.join(cyc_dir, "target.jsonl"))[1]}
    common_t = set(ft) & set(ct)
    check(common_t, f"no target list sample on both sides (magtensor-record {len(ft)}, Cyclone {len(ct)})")
    check(all(ft[k] == ct[k] for k in common_t), "target samples with the same key and update time differ")
    check(any(ft[k]["state"] == "TARGET_CLOSED" and ft[k]["confident"] for k in common_t),
          "no confident CLOSED target on both sides (the localiser closes the pass's target at shutdown)")
    report.append(f"target {len(common_t)} common, equal")
    # (No share of common samples is asserted: under load the two KEEP_LAST 1 readers drop
    # different samples of a burst; 13 of 17 was seen.)
    report.append(f"status {len(common)} common samples equal ({len(cs)} Cyclone, {len(fs)} Fast DDS)")
    check(max(ms) <= 1000, f"late-joining Cyclone reader got the calibration after {ms} ms (> 1 s)")
    report.append("late calibration reader: " + ", ".join(f"{x:.0f}" for x in ms) + " ms (after discovery: "
                  + ", ".join(f"{x:.0f}" for x in disc) + " ms)")
    for p in (loc, comp, ident):
        ok(p, p.stop())
    print("; ".join(report))


def tensors_of(path):
    _, ts = read_jsonl(path)
    # The compensator's wall clock differs between runs; everything else must be equal.
    for t in ts:
        t.pop("compensation_timestamp_ns")
    return {t["sequence_number"]: t for t in ts}


def case_cyclone_publishes(s):
    record_csv = os.path.join(s.o.work, "recorded.csv")
    a0 = s.acquisition("acquisition-record", "--record", record_csv, "--truth", "false")
    ok(a0, a0.wait_exit(60))
    # A calibration first, so the tensors of both replays are compensated with version 1.
    comp = s.start("compensation", "magtensor-compensation", "compensation.xml")
    ident = s.start("identification", "magtensor-identification", "identification-uniform-field.xml")
    comp.wait_log(r"event=state state=running", 30)
    ident.wait_log(r"event=identifier_ready", 30)
    a1 = s.acquisition("acquisition-calibrate", "--wait-readers", "2")
    ok(a1, a1.wait_exit(120))
    # Versions are time-based (deploy/security/README.md): take the one the compensator applied.
    version = int(comp.wait_log(r"event=calibration_applied version=(\d+) ", 60)[0].group(1))
    ok(ident, ident.stop())
    results = {}
    for who in ("cyclone", "fastdds"):
        out = os.path.join(s.o.work, who)
        rec = s.start(f"record-{who}", "magtensor-record", "record.xml", "--out", out, "--topics", "tensor",
                      "--until", "tensor=650", "--timeout-ms", "120000")
        rec.wait_log(r"event=matched topic=tensor writers=1", 30)
        if who == "cyclone":
            pub = s.cyclone("cyclone-pub", "pub", record_csv, "1")
        else:
            pub = s.start("acquisition-replay", "magtensor-acquisition", "acquisition.xml", "--source", "csv",
                          "--csv", record_csv, "--pace", "fast", "--wait-readers", "1")
        ok(pub, pub.wait_exit(120))
        ok(rec, rec.wait_exit(60))
        results[who] = tensors_of(os.path.join(out, "tensor.jsonl"))
    c, f = results["cyclone"], results["fastdds"]
    check(sorted(c) == list(range(650)) and sorted(f) == list(range(650)),
          f"incomplete: Cyclone replay {len(c)}, Fast DDS replay {len(f)} tensors")
    unequal = [k for k in f if c[k] != f[k]]
    check(not unequal, f"{len(unequal)} tensors differ, first sequence {unequal[:1]}: {c[unequal[0]]} vs {f[unequal[0]]}"
          if unequal else "")
    check(all(t["compensated_valid"] and t["calibration_version"] == version for t in c.values()),
          f"Cyclone's samples were not compensated with version {version}")
    ok(comp, comp.stop())
    print("Cyclone-published raw samples + navigation: 650/650 tensors equal to the Fast DDS replay's "
          f"(every field but the compensator's wall-clock stamp), compensated with version {version}")


def case_cyclone_requests(s):
    record_csv = os.path.join(s.o.work, "recorded.csv")
    a0 = s.acquisition("acquisition-record", "--record", record_csv, "--truth", "false")
    ok(a0, a0.wait_exit(60))
    with open(record_csv) as f:
        rows = [l for l in f.read().splitlines() if l and not l.startswith("#") and not l.startswith("array_id")]
    manoeuvre = [r.split(",") for r in rows if r.split(",")[3] == "calibration_manoeuvre"]
    untagged = os.path.join(s.o.work, "untagged.csv")
    with open(untagged, "w") as f:
        for r in manoeuvre:
            r[3] = "survey"
            f.write(",".join(r) + "\n")
    ident = s.start("identification", "magtensor-identification", "identification-uniform-field.xml")
    ident.wait_log(r"event=identifier_ready", 30)

    def request(kind, rid):
        p = s.cyclone(f"cyclone-request-{rid}", "request", kind, str(rid))
        ok(p, p.wait_exit(40))
        return ident.wait_log(rf"event=request_received request_id={rid} ", 10)[1]

    request("REQUEST_START_MANOEUVRE", 11)
    acq = s.start("acquisition-csv", "magtensor-acquisition", "acquisition.xml", "--source", "csv",
                  "--csv", untagged, "--pace", "fast", "--wait-readers", "1")
    ok(acq, acq.wait_exit(120))
    stop_at = request("REQUEST_STOP_MANOEUVRE", 12)
    m, at = ident.wait_log(r"event=calibration_published version=\d+ .*rank=(\d+) .*samples_used=(\d+)", 60)
    check(at > stop_at, "identified before Cyclone's stop request")
    check(m.group(1) == "36" and int(m.group(2)) == len(manoeuvre),
          f"expected rank 36 from {len(manoeuvre)} samples: {m.group(0)}")
    ok(ident, ident.stop())
    print(f"Cyclone start/stop requests delimited {len(manoeuvre)} untagged samples; rank 36 calibration")


def case_examples(s):
    """The minimal subscribers of examples/ (Fast DDS C++ and Cyclone DDS C) each receive every
    tensor of a run, and print the same values."""
    comp = s.start("compensation", "magtensor-compensation", "compensation.xml")
    comp.wait_log(r"event=state state=running", 30)
    fast = s.add(Proc("example-fastdds", [os.path.join(s.o.bin, "magtensor-example-fastdds-subscriber"),
                                          os.path.join(s.o.source, "deploy", "qos", "magtensor.xml"), INTEROP,
                                          str(s.o.domain), "650"], s.o.work))
    cyc = s.add(Proc("example-cyclone", [os.path.join(s.o.bin, "magtensor-example-cyclone-subscriber"),
                                         str(s.o.domain), "650"], s.o.work))
    fast.wait_log(r"event=tensor_writer_matched", 30)
    cyc.wait_log(r"event=tensor_writer_matched", 30)
    acq = s.acquisition("acquisition", "--wait-readers", "1")
    ok(acq, acq.wait_exit(120))
    ok(fast, fast.wait_exit(60))
    ok(cyc, cyc.wait_exit(60))
    lf, lc = fast.stdout.splitlines(), cyc.stdout.splitlines()
    check(len(lf) == 650 and len(lc) == 650, f"Fast DDS example printed {len(lf)}, Cyclone example {len(lc)} lines")
    check(sorted(int(l.split()[0]) for l in lf) == list(range(650)), "Fast DDS example: not sequences 0..649")
    check(lf == lc, "the two examples printed different values")
    ok(comp, comp.stop())
    print("examples: Fast DDS and Cyclone DDS subscribers each printed 650 identical tensor lines")


CASES = {"examples": case_examples,"cyclone_subscribes": case_cyclone_subscribes, "cyclone_publishes": case_cyclone_publishes,
         "cyclone_requests": case_cyclone_requests}


if __name__ == "__main__":
    sys.exit(mp_harness.run_cases(CASES, Session))
