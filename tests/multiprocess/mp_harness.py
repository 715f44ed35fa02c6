#!/usr/bin/env python3
"""Multi-process tests of the magtensor DDS suite, run by ctest (one case per test).

Each case starts the real processes (build/bin/magtensor-*) on loopback in its own DDS domain,
waits on conditions (log lines, exit codes, the recorder's JSON) with timeouts, and always
cleans up: children are stopped (SIGTERM, then SIGKILL), reaped, and Fast DDS shared-memory
segments left behind by this test are reported as a failure and removed.

Also the piece the other multi-process harnesses share (tests/interop, tests/tools,
tests/security, tests/localisation, tests/deployment): `Session` (processes of one test, their
cleanup) and `run_cases` (the command line, one case, cleanup guaranteed).

usage: mp_harness.py CASE --bin DIR --source DIR --domain N --work DIR
"""
import argparse
import os
import re
import signal
import socket
import sys
import time
import traceback

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "components", "tools"))
from magtensor_launch import LaunchError as TestFailure, Proc, check, shm_files, stop_and_clean  # noqa: E402

class Session:
    """The processes of one test case in its own DDS domain; cleanup() stops them all and
    removes the Fast DDS shared-memory files they left (a failure unless expected)."""

    def __init__(self, opts):
        self.opts = self.o = opts
        self.procs = []
        self.bin = opts.bin
        self.src = opts.source
        self.cfg = os.path.join(opts.source, "deploy", "config")
        self.scenario = os.path.join(opts.source, "deploy", "scenarios", "paper.xml")
        self.domain = str(opts.domain)
        os.makedirs(opts.work, exist_ok=True)
        self.work = opts.work
        self.shm_before = shm_files()
        self.expect_leftovers = False  # a case that kills a process on purpose

    def setup(self):
        """Runs inside run_cases' cleanup guarantee, before the case (a network, ...)."""

    def add(self, p):
        self.procs.append(p)
        return p

    def start(self, name, exe, config, *extra):
        args = [os.path.join(self.bin, exe), "--config", os.path.join(self.cfg, config),
                "--domain", self.domain, *extra]
        return self.add(Proc(name, args, self.work))

    def acquisition(self, name, *extra):
        return self.start(name, "magtensor-acquisition", "acquisition.xml", "--pace", "fast", *extra)

    def recorder(self, name, *extra):
        r = self.start(name, "magtensor-recorder", "recorder.xml", "--scenario", self.scenario,
                       "--out", os.path.join(self.work, name + ".csv"), *extra)
        return r

    def writer_sees_recorders(self, comp, n=1, timeout=20):
        """Waits for the compensator's own side of its match with n recorders: a recorder can
        see the tensor writer before the writer sees it, and a VOLATILE writer sends nothing to
        a reader it has not matched (a fast replay then loses its first tensors for it)."""
        i = 0
        for _ in range(n):
            i = comp.wait_writer_match("tensor", "recorder", timeout, i)

    def cleanup(self):
        problems, leftovers = stop_and_clean(self.procs, self.shm_before, self.opts.domain)
        if leftovers and not self.expect_leftovers:
            problems.append(f"shared-memory files left behind (removed now): {leftovers}")
        elif leftovers:
            print(f"removed {len(leftovers)} shared-memory files of the killed process")
        return problems


# ---------------------------------------------------------------------------------------------
# Cases

def expect_clean_exit(p, rc):
    check(rc == 0, f"{p.name} exited with {rc}; log: {p.log_path}")


def case_sequences_and_offline_equality(s):
    """Every raw sample's tensor arrives; tensors equal the offline computation to 1e-9;
    before any calibration the compensated fields are marked invalid."""
    comp = s.start("compensation", "magtensor-compensation", "compensation.xml")
    ident = s.start("identification", "magtensor-identification", "identification-uniform-field.xml")
    rec = s.recorder("recorder", "--timeout-ms", "60000")
    rec.wait_log(r"event=tensor_writer_matched", 20)
    s.writer_sees_recorders(comp)
    comp.wait_log(r"event=state state=running", 20)
    ident.wait_log(r"event=identifier_ready", 20)
    acq = s.acquisition("acquisition", "--wait-readers", "2")
    expect_clean_exit(acq, acq.wait_exit(60))
    expect_clean_exit(rec, rec.wait_exit(60))
    j = rec.json()
    check(j["met"] and j["missing"] == 0 and j["distinct_sequences"] == 650,
          f"sequences incomplete: {j['distinct_sequences']} of 650, missing {j['missing']}")
    check(j["duplicates"] == 0, f"{j['duplicates']} duplicate tensors")
    check(j["versions"].get("0", 0) > 0, "expected invalid tensors before the first calibration (manoeuvre first)")
    published = [k for k in j["versions"] if k != "0"]
    check(len(published) == 1 and j["versions"][published[0]] > 0, f"expected one calibration version: {j['versions']}")
    v = j["verify"]
    check(v["checked"] == j["tensors"] - j["versions"].get("0", 0) and v["unverifiable"] == 0,
          f"not every valid tensor could be recomputed: {v}")
    check(v["max_abs_diff_compensated_nT_per_m"] <= 1e-9,
          f"DDS tensors differ from compensatedTensor() offline by {v['max_abs_diff_compensated_nT_per_m']}")
    check(v["max_abs_diff_raw_nT_per_m"] <= 1e-9, f"raw G' differs by {v['max_abs_diff_raw_nT_per_m']}")
    cal = j["calibrations"][0]
    check(cal["method"] == "uniform-field" and cal["rank"] == 36, f"unexpected calibration {cal}")
    # Invalid tensors carry no made-up compensation.
    with open(os.path.join(s.work, "recorder.csv")) as f:
        rows = [l.split(",") for l in f.read().splitlines()[1:]]
    for r in rows:
        if r[2] == "0":
            check(all(float(x) == 0.0 for x in r[14:23]) and r[3] == "0",
                  f"invalid tensor {r[0]} carries compensated values")
    expect_clean_exit(comp, comp.stop())
    expect_clean_exit(ident, ident.stop())
    print(f"650/650 tensors, {v['checked']} recomputed offline, max |diff| "
          f"{v['max_abs_diff_compensated_nT_per_m']:.3g} nT/m")


def case_vehicle_eddy_offline_equality(s):
    """Issue 13 (METHOD §10): on the vehicle scenario the sensor-level-eddy calibration crosses
    DDS and the compensator's stateful eddy filter gives tensors equal to the offline
    computation (recorder: one EddyFilter per calibration version, fed in sequence order)."""
    s.scenario = os.path.join(s.src, "deploy", "scenarios", "vehicle.xml")
    comp = s.start("compensation", "magtensor-compensation", "compensation-vehicle.xml")
    ident = s.start("identification", "magtensor-identification", "identification-sensor-level-eddy.xml")
    rec = s.recorder("recorder", "--timeout-ms", "120000")
    rec.wait_log(r"event=tensor_writer_matched", 20)
    s.writer_sees_recorders(comp)
    comp.wait_log(r"event=state state=running", 20)
    ident.wait_log(r"event=identifier_ready", 20)
    acq = s.acquisition("acquisition", "--scenario", s.scenario, "--wait-readers", "2")
    expect_clean_exit(acq, acq.wait_exit(120))
    expect_clean_exit(rec, rec.wait_exit(120))
    j = rec.json()
    check(j["met"] and j["missing"] == 0 and j["distinct_sequences"] == 7025,
          f"sequences incomplete: {j['distinct_sequences']} of 7025, missing {j['missing']}")
    issued = [k for k in j["versions"] if k != "0"]  # versions are time-based: the one issued
    check(len(issued) == 1 and j["versions"][issued[0]] > 900, f"too few tensors compensated with one calibration: {j['versions']}")
    cal = j["calibrations"][0]
    check(cal["method"] == "sensor-level-eddy" and cal["rank"] == 84, f"unexpected calibration {cal}")
    v = j["verify"]
    check(v["checked"] == j["tensors"] - j["versions"].get("0", 0) and v["unverifiable"] == 0,
          f"not every valid tensor could be recomputed: {v}")
    check(v["max_abs_diff_compensated_nT_per_m"] <= 1e-9,
          f"DDS tensors differ from the offline stateful computation by {v['max_abs_diff_compensated_nT_per_m']}")
    expect_clean_exit(comp, comp.stop())
    expect_clean_exit(ident, ident.stop())
    print(f"7025/7025 tensors, {v['checked']} with eddy terms recomputed offline, max |diff| "
          f"{v['max_abs_diff_compensated_nT_per_m']:.3g} nT/m")


def case_late_compensator(s):
    """A compensator started after the calibration was published receives it (TRANSIENT_LOCAL)."""
    ident = s.start("identification", "magtensor-identification", "identification-uniform-field.xml")
    ident.wait_log(r"event=identifier_ready", 20)
    acq1 = s.acquisition("acquisition-1", "--wait-readers", "1")
    expect_clean_exit(acq1, acq1.wait_exit(60))
    version = ident.wait_log(r"event=calibration_published version=(\d+) ", 30)[0].group(1)
    comp = s.start("compensation", "magtensor-compensation", "compensation.xml")
    m, _ = comp.wait_log(r"event=calibration_applied version=(\d+) method=(\S+)", 20)
    check(m.group(1) == version and m.group(2) == "uniform-field", f"compensator applied {m.group(0)}")
    rec = s.recorder("recorder", "--timeout-ms", "60000")
    rec.wait_log(r"event=tensor_writer_matched", 20)
    s.writer_sees_recorders(comp)
    rec.wait_log(rf"event=calibration_received version={version} ", 20)
    # Identification is done: stop the identifier so the second run is compensated with
    # version 1 throughout (the compensator keeps what it applied).
    expect_clean_exit(ident, ident.stop())
    acq2 = s.acquisition("acquisition-2", "--wait-readers", "1")
    expect_clean_exit(acq2, acq2.wait_exit(60))
    expect_clean_exit(rec, rec.wait_exit(60))
    j = rec.json()
    check(j["met"] and j["missing"] == 0, f"sequences incomplete: {j}")
    check(j["versions"] == {version: 650}, f"expected every tensor compensated with version {version}: {j['versions']}")
    check(j["verify"]["max_abs_diff_compensated_nT_per_m"] <= 1e-9, f"offline mismatch {j['verify']}")
    # The figures of the DDS tensors equal the offline evaluation's (scoreCalibration, the
    # function magtensor-eval reports) for the same samples and calibration.
    dds, off = j["score"]["dds"], j["score"]["offline"]
    check(dds["samples"] == off["samples"] == 200, f"scored {dds['samples']} DDS tensors, offline {off['samples']}")
    for k in ("rms_before_nT_per_m", "rms_after_nT_per_m", "residual_percent", "compensated_eq32_percent"):
        check(abs(dds[k] - off[k]) <= 1e-9 * max(1.0, abs(off[k])), f"{k}: DDS {dds[k]} vs offline {off[k]}")
    expect_clean_exit(comp, comp.stop())
    print(f"late compensator applied version {version} before any sample; versions {j['versions']}; "
          f"DDS residual {dds['residual_percent']:.4f} % = offline {off['residual_percent']:.4f} %")


def case_identifier_takeover(s):
    """An identifier of another method started while the first is stopped takes over
    without restarting the compensator."""
    comp = s.start("compensation", "magtensor-compensation", "compensation.xml")
    first = s.start("identification-uniform-field", "magtensor-identification", "identification-uniform-field.xml")
    comp.wait_log(r"event=state state=running", 20)
    first.wait_log(r"event=identifier_ready", 20)
    acq1 = s.acquisition("acquisition-1", "--wait-readers", "2")
    expect_clean_exit(acq1, acq1.wait_exit(60))
    v1 = int(comp.wait_log(r"event=calibration_applied version=(\d+) method=uniform-field", 30)[0].group(1))
    expect_clean_exit(first, first.stop())
    # The other method's identifier: same compensator, new process, another config.
    second = s.start("identification-sensor-level", "magtensor-identification", "identification-sensor-level.xml")
    second.wait_log(r"event=identifier_ready", 20)
    acq2 = s.acquisition("acquisition-2", "--wait-readers", "2")
    expect_clean_exit(acq2, acq2.wait_exit(60))
    m, _ = comp.wait_log(r"event=calibration_applied version=(\d+) method=sensor-level "
                         r"kind=\S+ identifier=identification-sensor-level", 30)
    v2 = int(m.group(1))
    check(v2 > v1, f"takeover calibration has version {v2}, not above {v1} in use")
    # A survey run after the takeover: every tensor uses the new identifier's calibration.
    rec = s.recorder("recorder", "--timeout-ms", "60000")
    rec.wait_log(r"event=tensor_writer_matched", 20)
    s.writer_sees_recorders(comp)
    rec.wait_log(rf"event=calibration_received version={v2} method=sensor-level", 20)
    expect_clean_exit(second, second.stop())
    acq3 = s.acquisition("acquisition-3", "--wait-readers", "1")
    expect_clean_exit(acq3, acq3.wait_exit(60))
    expect_clean_exit(rec, rec.wait_exit(60))
    j = rec.json()
    check(j["met"] and j["missing"] == 0, f"sequences incomplete: {j}")
    check(j["versions"] == {str(v2): 650}, f"expected every tensor compensated with version {v2}: {j['versions']}")
    check(any(c["version"] == v2 and c["method"] == "sensor-level" and c["identifier"] == "identification-sensor-level"
              for c in j["calibrations"]), f"no sensor-level calibration version {v2} received: {j['calibrations']}")
    check(j["verify"]["max_abs_diff_compensated_nT_per_m"] <= 1e-9, f"offline mismatch {j['verify']}")
    check(comp.p.poll() is None, "the compensator was restarted or died")
    expect_clean_exit(comp, comp.stop())
    print(f"sensor-level identifier took over (version {v2} > {v1}), compensator pid {comp.p.pid} throughout; "
          f"residual {j['score']['dds']['residual_percent']:.3f} %")


def case_replay_and_stream(s):
    """A recorded CSV replays, and a TCP line stream on loopback delivers, every sample; bad
    lines in the stream are rejected and the good lines around them are kept. The log has one
    warning per episode (refused lines until 100 valid ones in a row) naming the first bad line,
    and one samples_resumed line with the episode's counts, not one warning per bad line: a
    flapping source (good, bad, good, bad...) is one episode too."""
    record = os.path.join(s.work, "recorded.csv")
    acq0 = s.acquisition("acquisition-record", "--record", record, "--truth", "false")
    expect_clean_exit(acq0, acq0.wait_exit(60))
    comp = s.start("compensation", "magtensor-compensation", "compensation.xml")
    comp.wait_log(r"event=state state=running", 20)
    rec = s.recorder("recorder-csv", "--timeout-ms", "60000")
    rec.wait_log(r"event=tensor_writer_matched", 20)
    s.writer_sees_recorders(comp)
    acq1 = s.start("acquisition-csv", "magtensor-acquisition", "acquisition.xml", "--source", "csv",
                   "--csv", record, "--pace", "fast", "--wait-readers", "1")
    expect_clean_exit(acq1, acq1.wait_exit(60))
    expect_clean_exit(rec, rec.wait_exit(60))
    j = rec.json()
    check(j["met"] and j["missing"] == 0, f"CSV replay incomplete: {j}")
    check(j["verify"]["max_abs_diff_raw_nT_per_m"] == 0.0, f"replayed G' differs: {j['verify']}")

    with open(record) as f:
        lines = [l for l in f.read().splitlines() if l and not l.startswith("#")]
    server = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    server.bind(("127.0.0.1", 0))
    server.listen(1)
    server.settimeout(20)
    port = server.getsockname()[1]
    rec2 = s.recorder("recorder-stream", "--timeout-ms", "60000")
    rec2.wait_log(r"event=tensor_writer_matched", 20)
    s.writer_sees_recorders(comp, 2)
    # A quiet run of 110 instead of deploy/config's 100: the end lines show the configured one is used.
    quiet, quiet_cfg = 110, os.path.join(s.work, "acquisition-quiet.xml")
    with open(os.path.join(s.cfg, "acquisition.xml")) as f:
        text = f.read()
    check('<refusal_log quiet_samples="100"/>' in text, "acquisition.xml no longer has <refusal_log quiet_samples=\"100\"/>")
    text = text.replace('<refusal_log quiet_samples="100"/>', f'<refusal_log quiet_samples="{quiet}"/>')
    text = text.replace('qos_file="../qos/magtensor.xml"', f'qos_file="{s.src}/deploy/qos/magtensor.xml"')
    text = text.replace('scenario="../scenarios/paper.xml"', f'scenario="{s.src}/deploy/scenarios/paper.xml"')
    with open(quiet_cfg, "w") as f:
        f.write(text)
    acq2 = s.start("acquisition-stream", "magtensor-acquisition", quiet_cfg, "--source", "stream",
                   "--stream", f"tcp://127.0.0.1:{port}", "--pace", "fast", "--wait-readers", "1")
    # (--pace fast: the whole file arrives in one burst, far above the 10 Hz profile; a fast
    # replay paces itself to the readers' acknowledgments, a real-time stream would not.)
    conn, _ = server.accept()
    # One bad line, 20 flapping pairs (good, bad), a run of 200 bad (a stuck source), each episode
    # followed by at least 120 good lines (more than the quiet run that ends it).
    bad_line, run, flaps = "1,2,not-a-sample", 200, 20
    stream, first, last = lines[:100], [], []  # lines[0] is the CSV header: stream line k is stream[k - 1]
    def episode(bad):
        first.append(len(stream) + bad.index(bad_line) + 1)
        stream.extend(bad)
        last.append(len(stream) - 1)
    episode([bad_line])
    stream.extend(lines[100:220])
    episode([x for l in lines[220:220 + flaps] for x in (l, bad_line)])
    stream.extend(lines[220 + flaps:360])
    episode([bad_line] * run)
    stream.extend(lines[360:])
    payload = "\n".join(stream) + "\n"
    rejected = 1 + flaps + run
    # Each episode ends at the quiet-th good line after its last bad one (column 2: sequence).
    ends = [int(stream[i + quiet].split(",")[1]) for i in last]
    conn.sendall(payload.encode())
    conn.close()
    server.close()
    expect_clean_exit(acq2, acq2.wait_exit(60))
    m, _ = acq2.wait_log(r"event=source_exhausted published=(\d+) rejected=(\d+)", 5)  # its last line
    check(m.groups() == ("650", str(rejected)), f"acquisition counters {m.groups()}, expected 650 published, "
          f"{rejected} rejected")
    warn = re.compile(r"level=warn .*event=sample_rejected source=tcp://127\.0\.0\.1:\d+ reason=wrong_field_count "
                      r"detail=\"?tcp://127\.0\.0\.1:\d+:(\d+):")
    named = [int(m.group(1)) for m in map(warn.search, acq2.lines) if m]
    check(named == first, f"refusal warnings name lines {named}, expected one per episode at {first}")
    rx = re.compile(r"event=samples_resumed source=\S+ sequence=(\d+) refused=(\d+) interleaved_valid=(\d+)")
    resumed = [tuple(map(int, m.groups())) for m in map(rx.search, acq2.lines) if m]
    want = [(e, n, k) for e, (n, k) in zip(ends, [(1, 0), (flaps, flaps - 1), (run, 0)])]
    check(resumed == want, f"samples_resumed (sequence, refused, interleaved valid) {resumed}, expected {want}")
    check(sum("event=sample_rejected" in l for l in acq2.lines) == 3, "a refusal logged outside its episode's warning")
    expect_clean_exit(rec2, rec2.wait_exit(60))
    j2 = rec2.json()
    check(j2["met"] and j2["missing"] == 0, f"stream incomplete: {j2}")
    check(j2["verify"]["max_abs_diff_raw_nT_per_m"] == 0.0, f"streamed G' differs: {j2['verify']}")
    expect_clean_exit(comp, comp.stop())
    print(f"CSV replay 650/650, TCP stream 650/650 with {rejected} bad lines (one, {flaps} flapping, a run of {run}) "
          "rejected in 3 episodes (3 warnings)")


def case_cli_and_config_errors(s):
    """--help works without a config; a bad config is refused naming file and element."""
    for exe in ("magtensor-acquisition", "magtensor-compensation", "magtensor-identification", "magtensor-recorder"):
        p = Proc(exe + "-help", [os.path.join(s.bin, exe), "--help"], s.work)
        s.procs.append(p)
        check(p.wait_exit(20) == 0 and "--config FILE" in p.stdout, f"{exe} --help failed: {p.stdout!r}")
    bad = os.path.join(s.work, "bad-identification.xml")
    with open(bad, "w") as f:
        f.write('<?xml version="1.0"?>\n<magtensor_component type="identification">\n'
                f'  <dds domain="{s.domain}" qos_file="{s.src}/deploy/qos/magtensor.xml"/>\n'
                '  <identification>\n    <array id="1" scenario="' + s.scenario + '"/>\n'
                '    <inputs manoeuvre="true"/>\n  </identification>\n</magtensor_component>\n')
    p = Proc("bad-config", [os.path.join(s.bin, "magtensor-identification"), "--config", bad], s.work)
    s.procs.append(p)
    check(p.wait_exit(20) == 2, "a config without <method> was not refused with exit code 2")
    p.wait_log(re.escape(bad) + r":4: /magtensor_component/identification: missing element <method>", 5)
    p = Proc("bad-method", [os.path.join(s.bin, "magtensor-identification"), "--config",
                            os.path.join(s.cfg, "identification-uniform-field.xml"), "--domain", s.domain,
                            "--method", "magic"], s.work)
    s.procs.append(p)
    check(p.wait_exit(20) == 1, "an unknown method was not refused")
    p.wait_log(r"identification method 'magic' unknown; known: .*uniform-field", 5)
    # A stream profile sized for another rate is refused, naming topic, rate and deadline.
    wrong = os.path.join(s.work, "acquisition-100hz.xml")
    with open(os.path.join(s.cfg, "acquisition.xml")) as f:
        text = f.read()
    text = text.replace('qos_file="../qos/magtensor.xml"', f'qos_file="{s.src}/deploy/qos/magtensor.xml"')
    text = text.replace('scenario="../scenarios/paper.xml"', f'scenario="{s.scenario}"')
    text = text.replace('<topic role="raw_sample" profile="sensor_10hz"/>', '<topic role="raw_sample" profile="sensor_100hz"/>')
    check("sensor_100hz" in text, "acquisition.xml no longer names the raw_sample profile")
    with open(wrong, "w") as f:
        f.write(text)
    p = Proc("wrong-rate", [os.path.join(s.bin, "magtensor-acquisition"), "--config", wrong, "--domain", s.domain,
                            "--pace", "fast"], s.work)
    s.procs.append(p)
    check(p.wait_exit(20) == 2, "a profile for another rate was not refused")
    p.wait_log(r"topic 'magtensor/raw_array_sample': QoS profile of a 10\.0+ Hz source needs a deadline "
               r"in \(0\.10+, 0\.30+\] s, the profile gives 0\.0250+ s", 5)
    # The compensator's flow element: a bad pace is refused naming file, line and element.
    flow = os.path.join(s.work, "compensation-bad-flow.xml")
    with open(os.path.join(s.cfg, "compensation.xml")) as f:
        text = f.read()
    text = text.replace('qos_file="../qos/magtensor.xml"', f'qos_file="{s.src}/deploy/qos/magtensor.xml"')
    text = text.replace('scenario="../scenarios/paper.xml"', f'scenario="{s.scenario}"')
    check('<flow pace="real-time"' in text, "compensation.xml no longer has its flow element")
    text = text.replace('<flow pace="real-time"', '<flow pace="sometimes"')
    with open(flow, "w") as f:
        f.write(text)
    p = Proc("bad-flow", [os.path.join(s.bin, "magtensor-compensation"), "--config", flow, "--domain", s.domain],
             s.work)
    s.procs.append(p)
    check(p.wait_exit(20) == 2, "a bad compensation pace was not refused with exit code 2")
    p.wait_log(re.escape(flow) + r":\d+: /magtensor_component/compensation/flow: pace must be real-time or fast, "
               r"not 'sometimes'", 5)
    # Full scales and limits: one check (XmlConfig::positive) and one message in every reader,
    # naming file, line, element path, attribute and the value as written.
    def refused_config(name, exe, base, anchor, element, problem):
        path = os.path.join(s.work, f"{name}.xml")
        with open(os.path.join(s.cfg, base)) as f:
            text = f.read()
        text = text.replace('qos_file="../qos/magtensor.xml"', f'qos_file="{s.src}/deploy/qos/magtensor.xml"')
        text = text.replace('scenario="../scenarios/paper.xml"', f'scenario="{s.scenario}"')
        check(anchor in text, f"{base} no longer has {anchor!r}")
        text = text.replace(anchor, anchor + "\n    " + element, 1)
        line = text[:text.index(element)].count("\n") + 1
        with open(path, "w") as f:
            f.write(text)
        p = Proc(name, [os.path.join(s.bin, exe), "--config", path, "--domain", s.domain], s.work)
        s.procs.append(p)
        check(p.wait_exit(20) == 2, f"{name}: {element} was not refused with exit code 2")
        p.wait_log(r"event=config_error .*" + re.escape(f"{path}:{line}: ") + problem, 5)

    refused_config("compensation-bad-full-scale", "magtensor-compensation", "compensation.xml", "<compensation>",
                   '<full_scale field_nT="0" gradient_nT_per_m="1e7"/>',
                   r"/magtensor_component/compensation/full_scale: attribute 'field_nT' must be a positive number, "
                   r"not '0'")
    refused_config("acquisition-bad-limits", "magtensor-acquisition", "acquisition.xml", "<acquisition>",
                   '<limits field_full_scale_nT="1e6" max_timestamp_jump_s="1e6"/>',
                   r"/magtensor_component/acquisition/limits: attribute 'max_timestamp_jump_s' must be a positive "
                   r"number at most 86400, not '1e6'")
    refused_config("acquisition-negative-limit", "magtensor-acquisition", "acquisition.xml", "<acquisition>",
                   '<limits position_max_m="-5"/>',
                   r"/magtensor_component/acquisition/limits: attribute 'position_max_m' must be a positive number, "
                   r"not '-5'")
    refused_config("compensation-bad-quiet-run", "magtensor-compensation", "compensation.xml", "<compensation>",
                   '<refusal_log quiet_samples="0"/>',
                   r"/magtensor_component/compensation/refusal_log: attribute 'quiet_samples' must be an integer in "
                   r"1\.\.1000000, not '0'")
    refused_config("acquisition-bad-quiet-run", "magtensor-acquisition", "acquisition.xml", "<acquisition>",
                   '<refusal_log quiet_samples="2.5"/>',
                   r"/magtensor_component/acquisition/refusal_log: attribute 'quiet_samples' must be an integer in "
                   r"1\.\.1000000, not '2\.5'")
    print("--help of every tool, config, method, QoS-rate, flow and full-scale errors named")


def case_liveliness_of_a_killed_component(s):
    """The status topic's liveliness reports a killed component; its shared-memory files are
    found and removed by the harness."""
    s.expect_leftovers = True
    mon = s.start("monitor", "magtensor-monitor", "monitor.xml")
    comp = s.start("compensation", "magtensor-compensation", "compensation.xml")
    mon.wait_log(r"event=component_status name=compensation .*state=running", 20)
    mon.wait_log(r"event=liveliness_changed alive=1 not_alive=0", 20)
    killed_at = time.monotonic()
    comp.p.kill()
    comp.wait_exit(10)
    mon.wait_log(r"event=liveliness_changed alive=0 not_alive=1", 10)
    noticed = time.monotonic() - killed_at
    check(noticed < 6, f"dead component noticed after {noticed:.1f} s (lease 3 s)")
    expect_clean_exit(mon, mon.stop())
    print(f"killed compensator reported not alive after {noticed:.1f} s")


def case_requests_drive_segments(s):
    """Calibration requests delimit a manoeuvre in an untagged stream; the identifier identifies
    on the stop request, not before."""
    record = os.path.join(s.work, "recorded.csv")
    acq0 = s.acquisition("acquisition-record", "--record", record, "--truth", "false")
    expect_clean_exit(acq0, acq0.wait_exit(60))
    with open(record) as f:
        rows = [l for l in f.read().splitlines() if l and not l.startswith("#") and not l.startswith("array_id")]
    manoeuvre = [r for r in rows if r.split(",")[3] == "calibration_manoeuvre"]
    untagged = os.path.join(s.work, "untagged.csv")
    with open(untagged, "w") as f:
        for r in manoeuvre:
            fields = r.split(",")
            fields[3] = "survey"
            f.write(",".join(fields) + "\n")
    ident = s.start("identification", "magtensor-identification", "identification-uniform-field.xml")
    ident.wait_log(r"event=identifier_ready", 20)

    def request(kind, rid):
        p = s.start(f"request-{kind}", "magtensor-request", "request.xml", "--kind", kind, "--request-id", str(rid))
        expect_clean_exit(p, p.wait_exit(20))
        return ident.wait_log(rf"event=request_received request_id={rid} ", 10)[1]

    request("start-manoeuvre", 1)
    acq = s.start("acquisition-csv", "magtensor-acquisition", "acquisition.xml", "--source", "csv", "--csv", untagged,
                  "--pace", "fast", "--wait-readers", "1")
    expect_clean_exit(acq, acq.wait_exit(60))
    stop_at = request("stop-manoeuvre", 2)
    m, published_at = ident.wait_log(r"event=calibration_published version=\d+ .*rank=(\d+) .*samples_used=(\d+)", 30)
    check(published_at > stop_at, "identified before the stop request")
    check(m.group(1) == "36" and int(m.group(2)) == len(manoeuvre),
          f"expected rank 36 from {len(manoeuvre)} samples: {m.group(0)}")
    expect_clean_exit(ident, ident.stop())
    print(f"start/stop requests delimited {len(manoeuvre)} untagged samples; rank 36 calibration published")


def case_real_time_pacing(s):
    """Paced in real time, samples leave at the scenario rate (a short copy of the reference
    scenario: 20 manoeuvre + 30 pass samples at 10 Hz = 5 s), and every tensor still arrives."""
    with open(s.scenario) as f:
        text = f.read()
    for old, new in (('name="manoeuvre" samples="400"', 'name="manoeuvre" samples="20"'),
                     ('name="pass" samples="250"', 'name="pass" samples="30"'),
                     ('<target_window segment="pass" first="0" count="50"/>',
                      '<target_window segment="pass" first="0" count="10"/>'),
                     ('<score segment="pass" first="50" count="200"/>', '<score segment="pass" first="10" count="20"/>')):
        check(old in text, f"paper.xml changed: no {old}")
        text = text.replace(old, new)
    short = os.path.join(s.work, "short.xml")
    with open(short, "w") as f:
        f.write(text)
    comp = s.start("compensation", "magtensor-compensation", "compensation.xml")
    comp.wait_log(r"event=state state=running", 20)
    rec = s.start("recorder", "magtensor-recorder", "recorder.xml", "--scenario", short, "--timeout-ms", "60000")
    rec.wait_log(r"event=tensor_writer_matched", 20)
    s.writer_sees_recorders(comp)
    acq = s.start("acquisition", "magtensor-acquisition", "acquisition.xml", "--scenario", short,
                  "--pace", "real-time", "--wait-readers", "1")
    acq.wait_log(r"event=state state=running", 20)
    t0 = time.monotonic()
    expect_clean_exit(acq, acq.wait_exit(60))
    elapsed = time.monotonic() - t0
    # 50 samples at 10 Hz: the last leaves 4.9 s after the first (a lower bound: a loaded
    # machine can only be slower; the margin covers the log-line latency).
    check(elapsed >= 4.5, f"50 samples at 10 Hz published in {elapsed:.2f} s: not paced (fast takes ~0.1 s)")
    expect_clean_exit(rec, rec.wait_exit(60))
    j = rec.json()
    check(j["met"] and j["distinct_sequences"] == 50 and j["missing"] == 0, f"incomplete: {j}")
    expect_clean_exit(comp, comp.stop())
    print(f"50 samples paced at 10 Hz in {elapsed:.2f} s, 50/50 tensors")


def short_scenario(s, name, manoeuvre, passing):
    """A copy of the reference scenario with `manoeuvre` + `passing` samples (10 Hz)."""
    with open(s.scenario) as f:
        text = f.read()
    for old, new in (('name="manoeuvre" samples="400"', f'name="manoeuvre" samples="{manoeuvre}"'),
                     ('name="pass" samples="250"', f'name="pass" samples="{passing}"'),
                     ('<target_window segment="pass" first="0" count="50"/>',
                      '<target_window segment="pass" first="0" count="10"/>'),
                     ('<score segment="pass" first="50" count="200"/>', '<score segment="pass" first="10" count="20"/>')):
        check(old in text, f"paper.xml changed: no {old}")
        text = text.replace(old, new)
    path = os.path.join(s.work, name)
    with open(path, "w") as f:
        f.write(text)
    return path


def case_frozen_tensor_reader(s):
    """One of two tensor readers is frozen (SIGSTOP) for 30 s, longer than its history (10 s of
    tensor_10hz) plus what the transport buffers (a UDP socket holds ~10 s of this stream):
    the other gets every tensor on time, the frozen one reports its gap after SIGCONT, and
    neither the acquisition nor the compensation waits for it."""
    short = short_scenario(s, "frozen.xml", 20, 380)  # 400 samples, 40 s at 10 Hz
    # UDP loopback only, as between the vehicle's computers. (Over Fast DDS 2.9 shared memory a
    # frozen listener's port is marked broken and each re-check holds the writer for the SHM
    # healthy_check_timeout_ms: 50 ms in our profile, 1 s by default; under heavy load that
    # added up to 0.26 s gaps for the healthy reader. See deploy/qos/magtensor.xml.)
    udp = ("--participant-profile", "magtensor_participant_loopback_udp")
    # The frozen reader's participant announces a 120 s lease (a copy of the QoS file with one
    # more participant profile), so the 30 s freeze stays a freeze: with the default 20 s lease
    # the writers remove the silent participant mid-freeze, and that removal alone once held
    # them 0.34 s on a loaded machine, a cost of a participant dying, which
    # liveliness_of_a_killed_component is about, not of a slow reader.
    with open(os.path.join(s.src, "deploy", "qos", "magtensor.xml")) as f:
        qos = f.read()
    check("</profiles>" in qos, "magtensor.xml has no </profiles>")
    qos = qos.replace("</profiles>", """<participant profile_name="frozen_reader_long_lease">
      <rtps><name>frozen-reader</name>
        <builtin>
          <discovery_config><leaseDuration><sec>120</sec></leaseDuration></discovery_config>
          <initialPeersList><locator><udpv4><address>127.0.0.1</address></udpv4></locator></initialPeersList>
        </builtin>
        <userTransports><transport_id>magtensor_loopback_udp</transport_id></userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>
  </profiles>""")
    long_qos = os.path.join(s.work, "magtensor-long-lease.xml")
    with open(long_qos, "w") as f:
        f.write(qos)
    long_lease = ("--qos", long_qos, "--participant-profile", "frozen_reader_long_lease")
    comp = s.start("compensation", "magtensor-compensation", "compensation.xml", *udp)
    comp.wait_log(r"event=state state=running", 20)
    healthy = s.start("recorder-healthy", "magtensor-recorder", "recorder.xml", "--scenario", short,
                      "--timeout-ms", "120000", "--out", os.path.join(s.work, "healthy.csv"), *udp)
    frozen = s.start("recorder-frozen", "magtensor-recorder", "recorder.xml", "--scenario", short,
                     "--timeout-ms", "120000", "--out", os.path.join(s.work, "frozen.csv"), *long_lease)
    healthy.wait_log(r"event=tensor_writer_matched", 20)
    frozen.wait_log(r"event=tensor_writer_matched", 20)
    s.writer_sees_recorders(comp, 2)
    acq = s.start("acquisition", "magtensor-acquisition", "acquisition.xml", "--scenario", short,
                  "--pace", "real-time", "--wait-readers", "1", *udp)
    acq.wait_log(r"event=state state=running", 20)
    t0 = time.monotonic()
    time.sleep(3.0)  # the frozen reader first receives a few seconds of tensors
    os.kill(frozen.p.pid, signal.SIGSTOP)
    try:
        time.sleep(30.0)
    finally:
        os.kill(frozen.p.pid, signal.SIGCONT)
    expect_clean_exit(acq, acq.wait_exit(60))
    elapsed = time.monotonic() - t0
    # 400 samples at 10 Hz: the last leaves 39.9 s after the first. A writer that waited for
    # the frozen reader (5 s per 50 samples before this issue) would take far longer.
    check(elapsed < 42.0, f"acquisition took {elapsed:.1f} s for 40 s of samples: a writer waited")
    expect_clean_exit(healthy, healthy.wait_exit(30))
    j = healthy.json()
    check(j["met"] and j["missing"] == 0 and j["gaps"] == 0, f"the healthy reader lost tensors: {j}")
    m, _ = frozen.wait_log(r"event=sequence_gap .*first_missing=(\d+) missing=(\d+) resumed_at=(\d+)", 20)
    missing = int(m.group(2))
    check(missing >= 50, f"frozen 30 s, but only {missing} tensors reported missing")
    # On time while the other reader is frozen: from the tensor before its gap to the one it
    # resumed with, no two consecutive tensors of the healthy reader are more than two sample
    # periods apart.
    first, last = int(m.group(1)) - 1, int(m.group(3))
    with open(os.path.join(s.work, "healthy.csv")) as f:
        rows = [l.split(",") for l in f.read().splitlines()[1:]]
    received = {int(r[0]): int(r[-1]) for r in rows}
    window = [received[q] for q in range(first, last + 1)]
    worst = max(b - a for a, b in zip(window, window[1:])) / 1e9
    check(worst <= 0.2, f"while the other reader was frozen the healthy one waited {worst:.3f} s between two "
          f"tensors (> 2 periods of 0.1 s)")
    rc = frozen.stop()
    check(rc in (0, 3), f"frozen recorder exited with {rc}")
    jf = frozen.json()
    check(jf["gaps"] >= 1 and jf["missing"] >= 50, f"frozen reader's summary shows no gap: {jf}")
    expect_clean_exit(comp, comp.stop())
    print(f"healthy reader 400/400, longest wait {worst * 1000:.0f} ms while the other was frozen; frozen reader "
          f"reported {missing} missing tensors after SIGCONT; acquisition ran {elapsed:.1f} s")


def case_fast_replay_slow_tensor_reader(s):
    """Issue 8: in a fast replay a tensor reader that is alive but slow (stopped 0.3 s of every
    0.4 s) gets every tensor from a compensator run with --pace fast (bounded waits for its
    acknowledgments, on the compensator's worker thread); a compensator in real time (the
    default) never waits for a tensor reader, even one frozen throughout the replay."""
    import threading
    comp = s.start("compensation-fast", "magtensor-compensation", "compensation.xml", "--pace", "fast",
                   "--ack-wait-ms", "10000")
    comp.wait_log(r"event=pace mode=fast queue=1000 ", 20)  # 10 histories of sensor_10hz
    slow = s.recorder("recorder-slow", "--timeout-ms", "120000")
    slow.wait_log(r"event=tensor_writer_matched", 20)
    # and the writer's side of that match (a VOLATILE writer sends nothing to an unmatched reader)
    comp.wait_log(r"event=endpoint_matched topic=magtensor/tensor side=writer readers=1 ", 20)
    done = threading.Event()

    def stop_and_go():
        while not done.is_set():
            os.kill(slow.p.pid, signal.SIGSTOP)
            done.wait(0.3)
            os.kill(slow.p.pid, signal.SIGCONT)
            done.wait(0.1)

    t = threading.Thread(target=stop_and_go, daemon=True)
    t.start()
    try:
        acq = s.acquisition("acquisition-fast", "--wait-readers", "1", "--truth", "false")
        expect_clean_exit(acq, acq.wait_exit(120))
        expect_clean_exit(slow, slow.wait_exit(120))
    finally:
        done.set()
        t.join(5)
        if slow.p.poll() is None:
            os.kill(slow.p.pid, signal.SIGCONT)
    j = slow.json()
    check(j["met"] and j["missing"] == 0 and j["gaps"] == 0, f"the slow reader lost tensors in a fast replay: {j}")
    expect_clean_exit(comp, comp.stop())
    m, _ = comp.wait_log(r"event=compensation_stopped received=(\d+) published=(\d+)", 5)
    check(m.group(2) == "650", f"fast compensator published {m.group(2)} of 650")

    # Real time: the reader frozen for the whole replay; the compensator goes on without it.
    rt = s.start("compensation-rt", "magtensor-compensation", "compensation.xml")
    rt.wait_log(r"event=state state=running", 20)
    frozen = s.recorder("recorder-frozen", "--timeout-ms", "120000")
    frozen.wait_log(r"event=tensor_writer_matched", 20)
    rt.wait_log(r"event=endpoint_matched topic=magtensor/tensor side=writer readers=1 ", 20)
    os.kill(frozen.p.pid, signal.SIGSTOP)
    try:
        acq = s.acquisition("acquisition-rt", "--wait-readers", "1", "--truth", "false")
        expect_clean_exit(acq, acq.wait_exit(120))
        # Every raw sample was acknowledged by the compensator (the acquisition waited for
        # that), so all 650 were compensated and written, with the reader still frozen.
        expect_clean_exit(rt, rt.stop())
    finally:
        os.kill(frozen.p.pid, signal.SIGCONT)
    m, _ = rt.wait_log(r"event=compensation_stopped received=(\d+) published=(\d+)", 5)
    check(m.group(2) == "650", f"real-time compensator published {m.group(2)} of 650 with a frozen reader")
    waited = [l for l in rt.lines if "event=ack_timeout" in l or "event=pace " in l]
    check(not waited, f"the real-time compensator waited for a tensor reader: {waited[:2]}")
    frozen.stop()
    print(f"fast replay: slow reader {j['distinct_sequences']}/650, no gap; "
          f"real time: 650 published while the only tensor reader was frozen, no wait")


def case_incompatible_foreign_writer(s):
    """A foreign writer offering no deadline on the raw-sample topic is refused by the
    compensator, which logs the policy and the remote writer and counts it in its status."""
    mon = s.start("monitor", "magtensor-monitor", "monitor.xml")
    comp = s.start("compensation", "magtensor-compensation", "compensation.xml")
    comp.wait_log(r"event=state state=running", 20)
    foreign = Proc("foreign-writer", [os.path.join(s.bin, "magtensor-test-foreign-writer"),
                                      os.path.join(s.src, "deploy", "qos", "magtensor.xml"), s.domain,
                                      "magtensor/raw_array_sample", "20000"], s.work)
    s.procs.append(foreign)
    foreign.wait_log(r"event=foreign_writer_ready", 20)
    m, _ = comp.wait_log(r"event=requested_incompatible_qos topic=magtensor/raw_array_sample policy=(\S+) "
                         r"count=\d+ remote=(.*)$", 20)
    check(m.group(1) == "DEADLINE", f"incompatibility reported for policy {m.group(1)}, expected DEADLINE")
    mon.wait_log(r"event=component_status name=compensation .*incompatible_qos=[1-9]", 20)
    expect_clean_exit(comp, comp.stop())
    expect_clean_exit(foreign, foreign.stop())
    expect_clean_exit(mon, mon.stop())
    print(f"foreign writer refused: policy DEADLINE, remote {m.group(2)}; counted in the status")


def case_deadline_when_paused(s):
    """Acquisition paused (SIGSTOP) for 1.5 s against a 0.25 s deadline: the compensator logs
    the missed deadline once with the remote writer, its status counts it, the monitor shows
    it, and the resumed acquisition re-anchors its pacing instead of bursting."""
    short = short_scenario(s, "paused.xml", 20, 60)  # 8 s at 10 Hz
    mon = s.start("monitor", "magtensor-monitor", "monitor.xml")
    comp = s.start("compensation", "magtensor-compensation", "compensation.xml")
    comp.wait_log(r"event=state state=running", 20)
    acq = s.start("acquisition", "magtensor-acquisition", "acquisition.xml", "--scenario", short,
                  "--pace", "real-time", "--wait-readers", "1")
    acq.wait_log(r"event=state state=running", 20)
    mon.wait_log(r"event=component_status name=compensation .*received=[1-9]", 20)
    os.kill(acq.p.pid, signal.SIGSTOP)
    try:
        time.sleep(1.5)
    finally:
        os.kill(acq.p.pid, signal.SIGCONT)
    m, i = comp.wait_log(r"event=requested_deadline_missed topic=magtensor/raw_array_sample count=\d+ "
                         r"writers=(\S+)", 10)
    comp.wait_log(r"event=requested_deadline_missed_ended topic=magtensor/raw_array_sample count=(\d+)", 10, i)
    check(len([l for l in comp.lines if "event=requested_deadline_missed topic=magtensor/raw_array_sample" in l]) == 1,
          "the missed deadline was logged more than once for one pause")
    mon.wait_log(r"event=component_status name=compensation .*deadline_missed=[1-9]", 10)
    acq.wait_log(r"event=pacing_slip", 10)
    expect_clean_exit(acq, acq.wait_exit(30))
    expect_clean_exit(comp, comp.stop())
    expect_clean_exit(mon, mon.stop())
    print(f"pause reported once by the compensator (writer {m.group(1)}), counted in its status")


CASES = {
    "frozen_tensor_reader": case_frozen_tensor_reader,
    "fast_replay_slow_tensor_reader": case_fast_replay_slow_tensor_reader,
    "incompatible_foreign_writer": case_incompatible_foreign_writer,
    "deadline_when_paused": case_deadline_when_paused,
    "real_time_pacing": case_real_time_pacing,
    "liveliness_of_a_killed_component": case_liveliness_of_a_killed_component,
    "requests_drive_segments": case_requests_drive_segments,
    "sequences_and_offline_equality": case_sequences_and_offline_equality,
    "late_compensator": case_late_compensator,
    "identifier_takeover": case_identifier_takeover,
    "replay_and_stream": case_replay_and_stream,
    "cli_and_config_errors": case_cli_and_config_errors,
    "vehicle_eddy_offline_equality": case_vehicle_eddy_offline_equality,
}


class Interrupted(BaseException):
    """SIGTERM (ctest's timeout, a supervisor): leave the case, still clean up."""


def run_cases(cases, make_session=Session, argv=None, domain=True, extra_args=(), prepare=None):
    """The command line every multi-process harness takes (CASE --bin DIR --source DIR
    [--domain N] --work DIR, plus extra_args: ((flags...), argparse keywords) pairs; no CASE
    when `cases` is one function); runs that case with make_session(opts), and whatever
    happens (a check failing, a harness bug, SIGTERM, Ctrl-C) then runs session.cleanup(),
    whose problems fail the test too. prepare(opts), if given, runs first and may return an
    exit code to end with (a skip). Returns the exit code: 0 passed, 1 failed."""
    ap = argparse.ArgumentParser()
    if callable(cases):
        cases = {"": cases}
        ap.set_defaults(case="")
    else:
        ap.add_argument("case", choices=sorted(cases))
    ap.add_argument("--bin", required=True)
    ap.add_argument("--source", required=True)
    if domain:
        ap.add_argument("--domain", type=int, required=True)
    ap.add_argument("--work", required=True)
    for flags, kw in extra_args:
        ap.add_argument(*flags, **kw)
    opts = ap.parse_args(argv)
    if prepare is not None:
        rc = prepare(opts)
        if rc is not None:
            return rc

    def on_sigterm(sig, _frame):
        raise Interrupted(sig)
    previous = signal.signal(signal.SIGTERM, on_sigterm)
    failure = None
    s = None
    try:
        s = make_session(opts)
        s.setup()
        cases[opts.case](s)
    except TestFailure as e:
        failure = str(e)
    except (Interrupted, KeyboardInterrupt) as e:
        failure = f"interrupted ({type(e).__name__} {e})"
    except Exception as e:  # a harness bug: still clean up
        traceback.print_exc()
        failure = f"{type(e).__name__}: {e}"
    signal.signal(signal.SIGTERM, signal.SIG_IGN)  # the cleanup runs to its end (bounded waits)
    try:
        problems = s.cleanup() if s is not None else []
    finally:
        signal.signal(signal.SIGTERM, previous)
    if failure:
        print("FAILED:", failure)
    for p in problems:
        print("FAILED:", p)
    return 1 if failure or problems else 0


def main():
    return run_cases(CASES)


if __name__ == "__main__":
    sys.exit(main())
