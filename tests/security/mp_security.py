#!/usr/bin/env python3
"""DDS Security deployment mode and calibration attacks, with the real processes (issue 10).

usage: mp_security.py CASE --bin DIR --source DIR --domain N --work DIR

Cases:
  secured_pipeline   the pipeline with every process authenticated, encrypted and access-controlled
                     works end to end; a participant of another CA and one without security receive
                     nothing and inject nothing; a valid participant without the calibration
                     permission cannot create a calibration writer, and the calibration in use stays.
  capture            in a network namespace of its own, a tcpdump capture of the secured pipeline
                     (UDP on loopback only) holds none of the tensor or E/F values; the same capture
                     without security does (so the search is shown to work).
  calibration_attacks without security: the injected calibrations of issue 10 (E = 1e300, kind
                     none/unknown, version 2^64-1) are refused, counted and never applied; the
                     recorder does not abort on an unknown kind; a legitimate calibration still wins.
The harness (tests/multiprocess/mp_harness.py) waits on conditions and cleans up processes and
shared memory even on failure.
"""
import json
import os
import re
import shutil
import struct
import subprocess
import sys
import time

here = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(here, "..", "multiprocess"))
sys.path.insert(0, os.path.join(here, "..", "..", "components", "tools"))
from magtensor_launch import LaunchError as TestFailure, Proc, check  # noqa: E402
import mp_harness  # noqa: E402


def make_material(s, out, *ids):
    script = os.path.join(s.src, "deploy", "security", "make-security.sh")
    r = subprocess.run(["bash", script, out, *ids], capture_output=True, text=True, timeout=120)
    check(r.returncode == 0, f"make-security.sh failed: {r.stderr}")
    return out


def secure(s, d, identity=None):
    return ["--security-dir", d] + (["--security-identity", identity] if identity else [])


def inject(s, name, *extra):
    return s.start(name, "magtensor-test-inject", os.path.join(here, "inject.xml"), *extra)


def start_inject(s, name, *extra):
    args = [os.path.join(s.bin, "magtensor-test-inject"), "--config", os.path.join(here, "inject.xml"),
            "--domain", s.domain, *extra]
    p = Proc(name, args, s.work)
    s.procs.append(p)
    return p


def guid_of(p, timeout=60):
    """The GUID prefix a process's participant announces (its participant_created line)."""
    return p.wait_log(r"event=participant_created .*guid=([0-9a-f.]+)", timeout)[0].group(1)


def pair_report(procs):
    """Which secured participants of `procs` never authenticated each other, from their own
    participant_discovered / participant_authenticated lines (Participant's discovery listener)."""
    guids = {p.name: guid_of(p, 1) for p in procs}
    out = []
    for a in procs:
        for b in procs:
            if a is b:
                continue
            g = guids[b.name]
            seen = any(f"event=participant_discovered remote={g} " in l for l in list(a.lines))
            auth = any(f"event=participant_authenticated remote={g}" in l for l in list(a.lines))
            if not auth:
                out.append(f"{a.name} {'discovered but never authenticated' if seen else 'never discovered'} {b.name}")
    return "; ".join(out) or "every pair authenticated"


_MATCH = r'event=endpoint_(matched|unmatched) topic={topic} side={side} \w+=\d+ remote="?([^" ]+)(?: \(([^@)]+)@)?'


def matched_names(p, topic, side):
    """Names of the remote participants an endpoint of p has matched now (its own log)."""
    rx = re.compile(_MATCH.format(topic=re.escape(topic), side=side))
    now = {}
    for line in list(p.lines):
        m = rx.search(line)
        if m:
            if m.group(1) == "matched":
                now[m.group(2)] = m.group(3) or "(own participant)"
            else:
                now.pop(m.group(2), None)
    return sorted(now.values())


def wait_matched(p, topic, side, names, timeout, peers):
    """Waits until p's own `side` of `topic` has matched every participant in names; on timeout
    fails naming what is matched and which secured pairs never authenticated."""
    deadline = time.monotonic() + timeout
    while not set(names) <= set(matched_names(p, topic, side)):
        if time.monotonic() > deadline:
            raise TestFailure(f"{p.name}: {topic} {side} matched {matched_names(p, topic, side)} after {timeout} s, "
                              f"wanted {sorted(names)}; {pair_report(peers)}")
        if p.p.poll() is not None:
            raise TestFailure(f"{p.name} exited ({p.p.returncode}); log {p.log_path}")
        time.sleep(0.05)


def pipeline(s, sec, profile=None, recorder_extra=()):
    """compensation + identification + recorder, all matched on both sides (capture case)."""
    prof = ["--participant-profile", profile] if profile else []
    comp = s.start("compensation", "magtensor-compensation", "compensation.xml", *sec("compensation"), *prof)
    ident = s.start("identification", "magtensor-identification", "identification-uniform-field.xml",
                    *sec("identification-uniform-field"), *prof)
    # --linger-ms: the calibration may arrive after the last tensor (another topic).
    rec = s.recorder("recorder", "--timeout-ms", "90000", "--linger-ms", "3000", *sec("recorder"), *prof,
                     *recorder_extra)
    rec.wait_log(r"event=tensor_writer_matched", 40)
    comp.wait_log(r"event=state state=running", 40)
    ident.wait_log(r"event=identifier_ready", 40)
    # Both sides of the matches the run depends on (secured discovery is slow on a loaded host):
    # the compensator's tensor writer sees the recorder, and its calibration reader sees the
    # identifier's writer — otherwise a fast replay can end before the calibration arrives.
    peers = [comp, ident, rec]
    wait_matched(comp, "magtensor/tensor", "writer", ["recorder"], 120, peers)
    wait_matched(comp, "magtensor/calibration", "reader", ["identification-uniform-field"], 120, peers)
    wait_matched(ident, "magtensor/calibration", "writer", ["compensation", "recorder"], 120, peers)
    return comp, ident, rec


def run_acquisition(s, sec, name="acquisition", profile=None, readers="2", peers=()):
    """One fast acquisition run that must find its readers (its own writer side, --wait-readers)
    before it publishes: if it starts with readers missing the test fails at once, naming the
    secured pairs that never authenticated, instead of a recorder timing out 90 s later."""
    prof = ["--participant-profile", profile] if profile else []
    acq = s.acquisition(name, "--wait-readers", readers, "--reader-wait-ms", str(READER_WAIT_MS), *sec("acquisition"),
                        *prof)
    m, i = acq.wait_log(r"event=readers_(matched|missing)", READER_WAIT_MS / 1000 + 60)
    if m.group(1) == "missing":
        report = pair_report([acq, *peers]) if sec("acquisition") else ""
        raise TestFailure(f"{name} started with readers missing ({acq.lines[i].split('event=')[1]}); {report}")
    rc = acq.wait_exit(120)
    check(rc == 0, f"{name} exited with {rc}; log {acq.log_path}")


# How long an acquisition waits for its readers. Secured matching of a new participant took
# 0.01-1.1 s in the runs measured (notes/10b.md); a pair that has not matched in 30 s never did.
READER_WAIT_MS = 30000
# Secured participants on one host over UDP, not shared memory: over Fast DDS 2.9.1's SHM a pair
# of participants started together sometimes never authenticates (deploy/qos/magtensor.xml, the
# profile's comment; notes/10b.md). This was the secured pipeline's flake.
SECURE_PROFILE = "magtensor_participant_loopback_secure"


def refused(p, spy, spy_guid, timeout=60):
    """p and a participant that must not get in: discovered, and the authentication refused on
    one side (which side runs the handshake request depends on the GUIDs)."""
    p.wait_log(rf"event=participant_discovered remote={re.escape(spy_guid)} ", timeout)
    g = guid_of(p, 1)
    deadline = time.monotonic() + timeout
    while not (any(f"event=participant_authentication_failed remote={spy_guid}" in l for l in list(p.lines)) or
               any(f"event=participant_authentication_failed remote={g}" in l for l in list(spy.lines))):
        check(time.monotonic() < deadline, f"{spy.name} was not refused by {p.name} within {timeout} s")
        time.sleep(0.05)


def case_secured_pipeline(s):
    sec_dir = make_material(s, os.path.join(s.work, "sec"), "acquisition:acquisition", "compensation:compensation",
                            "identification-uniform-field:identifier", "recorder:observer", "observer:observer")
    other_ca = make_material(s, os.path.join(s.work, "other-ca"), "intruder:identifier", "recorder:observer")
    sec = lambda ident: secure(s, sec_dir, ident)  # noqa: E731
    prof = ["--participant-profile", SECURE_PROFILE]
    comp = s.start("compensation", "magtensor-compensation", "compensation.xml", *sec("compensation"), *prof)
    ident = s.start("identification", "magtensor-identification", "identification-uniform-field.xml",
                    *sec("identification-uniform-field"), *prof)
    comp.wait_log(r"event=state state=running", 40)
    ident.wait_log(r"event=identifier_ready", 40)
    peers = [comp, ident]
    wait_matched(comp, "magtensor/calibration", "reader", ["identification-uniform-field"], 120, peers)
    wait_matched(ident, "magtensor/calibration", "writer", ["compensation"], 120, peers)
    # Eavesdroppers before any data flows, each seen and refused by compensation and
    # identification: one of another CA, one without security. They run to the end.
    spy_ca = s.start("spy-other-ca", "magtensor-recorder", "recorder.xml", "--timeout-ms", "600000",
                     *secure(s, other_ca, "recorder"), *prof)
    spy_plain = s.start("spy-plain", "magtensor-recorder", "recorder.xml", "--timeout-ms", "600000", *prof)
    for spy in (spy_ca, spy_plain):
        g = guid_of(spy)
        for p in peers:
            refused(p, spy, g)
    # Calibration first (as the interop test): the identifier's manoeuvre run, then the checked
    # run only once the compensator applies the calibration, so every checked tensor uses it
    # (in one fast run the calibration can come after the last tensor: all at version 0, seen once).
    run_acquisition(s, sec, "acquisition-calibrate", SECURE_PROFILE, "raw_sample=2,navigation=1", peers)
    in_use = ident.wait_log(r"event=calibration_published version=(\d+) ", 60)[0].group(1)
    comp.wait_log(rf"event=calibration_applied version={in_use} ", 30)
    rec = s.recorder("recorder", "--timeout-ms", "90000", *sec("recorder"), *prof)
    peers.append(rec)
    rec.wait_log(rf"event=calibration_received version={in_use} ", 120)  # TRANSIENT_LOCAL: late joiners get it
    wait_matched(comp, "magtensor/tensor", "writer", ["recorder"], 120, peers)
    rec.wait_log(r"event=tensor_writer_matched", 60)
    # No second identification during the checked run: the compensator keeps the calibration.
    check(ident.stop() == 0, "identification did not stop cleanly")
    run_acquisition(s, sec, "acquisition", SECURE_PROFILE, "raw_sample=1", [comp, rec])
    check(rec.wait_exit(90) == 0, f"recorder failed; log {rec.log_path}")
    j = rec.json()
    check(j["met"] and j["missing"] == 0 and j["distinct_sequences"] == 650,
          f"secured pipeline incomplete: {j['distinct_sequences']} of 650")
    check(j["versions"] == {in_use: 650}, f"not every tensor with calibration {in_use}: {j['versions']}")
    check(j["calibrations"] and "score" in j, f"the secured recorder received no calibration: {j['calibrations']}")
    check(j["score"]["dds"]["residual_percent"] < 1.0, f"secured pipeline residual {j['score']['dds']}")
    for spy in (spy_ca, spy_plain):
        spy.stop()
        js = spy.json()
        check(js["tensors"] == 0 and not js["calibrations"], f"{spy.name} received data: {js}")
    # Injection attempts while the compensator runs.
    for name, extra in (("inject-other-ca", secure(s, other_ca, "intruder")), ("inject-plain", [])):
        p = start_inject(s, name, "--match-wait-ms", "6000", *extra, *prof)
        check(p.wait_exit(60) == 0, f"{name} failed to run; log {p.log_path}")
        check(p.json()["matched"] == 0, f"{name} matched a reader: {p.stdout}")
    # A valid participant without the calibration permission cannot even create the writer.
    p = start_inject(s, "inject-no-permission", "--match-wait-ms", "3000", *secure(s, sec_dir, "observer"), *prof)
    rc = p.wait_exit(60)
    check(rc != 0, f"an observer identity created a calibration writer (rc {rc})")
    p.wait_log(r"level=error", 5)
    # The calibration in use did not change: the compensator applied exactly one.
    applied = [l for l in comp.lines if "event=calibration_applied" in l]
    check(len(applied) == 1 and f"version={in_use} " in applied[0], f"compensator applied: {applied}")
    reached = [l for l in comp.lines if "event=calibration" in l and ("intruder" in l or "injected" in l)]
    check(not reached, f"an injected calibration reached the compensator: {reached[:2]}")
    # A second run after the attacks: still the legitimate calibration on every tensor.
    rec2 = s.recorder("recorder-2", "--timeout-ms", "90000", *sec("recorder"), *prof)
    wait_matched(comp, "magtensor/tensor", "writer", ["recorder"], 120, [comp, rec2])
    rec2.wait_log(r"event=tensor_writer_matched", 60)
    run_acquisition(s, sec, "acquisition-2", SECURE_PROFILE, "raw_sample=1", [comp, rec2])
    check(rec2.wait_exit(90) == 0, "recorder-2 failed")
    j2 = rec2.json()
    check(j2["versions"] == {in_use: 650}, f"after the attacks: {j2['versions']}")
    check(comp.stop() == 0, f"compensation did not stop cleanly; log {comp.log_path}")
    print(f"secured pipeline 650/650 twice with calibration {in_use} (applied before the run); other-CA and "
          f"plain participants refused, received 0 and matched 0; observer identity refused a calibration writer")


def doubles_in(values):
    return [struct.pack("<d", float(v)) for v in values if float(v) != 0.0]


def capture_run(s, tag, sec_dir):
    """One pipeline run over UDP loopback under tcpdump; returns (pcap bytes, needles, hits)."""
    pcap = os.path.join(s.work, f"{tag}.pcap")
    sec = (lambda ident: secure(s, sec_dir, ident)) if sec_dir else (lambda ident: [])  # noqa: E731
    dump = subprocess.Popen(["tcpdump", "-i", "lo", "-U", "-n", "-s", "0", "-w", pcap, "udp"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 10
        while not os.path.exists(pcap) and time.monotonic() < deadline:
            time.sleep(0.1)
        check(os.path.exists(pcap), "tcpdump did not start")
        rec_csv = os.path.join(s.work, f"{tag}-tensors.csv")
        comp, ident, rec = pipeline(s, sec, "magtensor_participant_loopback_udp",
                                    ("--out", rec_csv))
        run_acquisition(s, sec, f"acquisition-{tag}", "magtensor_participant_loopback_udp", peers=[comp, ident, rec])
        check(rec.wait_exit(90) == 0, f"recorder ({tag}) failed; log {rec.log_path}")
        j = rec.json()
        check(j["met"], f"{tag}: pipeline incomplete {j['distinct_sequences']}")
        for p in (comp, ident):
            p.stop()
        s.procs = [p for p in s.procs if p.p.poll() is None]
    finally:
        time.sleep(0.5)
        dump.terminate()
        dump.wait(10)
    with open(pcap, "rb") as f:
        data = f.read()
    check(j["calibrations"], f"{tag}: the recorder received no calibration")
    cal = j["calibrations"][0]
    needles = doubles_in(cal["e"] + cal["f"])
    with open(rec_csv) as f:
        rows = [l.split(",") for l in f.read().splitlines()[1:]]
    tensor_values = [x for r in rows[-50:] for x in r[5:23]]  # G' and Ĝ of 50 compensated tensors
    tensor_needles = doubles_in(tensor_values)
    return data, sum(n in data for n in needles), len(needles), sum(n in data for n in tensor_needles), len(tensor_needles)


def case_capture(s):
    # Our own network namespace (loopback only): the capture sees nothing but this test.
    if os.environ.get("MAGTENSOR_IN_NETNS") != "1":
        env = dict(os.environ, MAGTENSOR_IN_NETNS="1")
        pre = ["unshare", "-n"] if os.geteuid() == 0 else ["unshare", "-r", "-n"]
        cmd = pre + ["sh", "-c", 'ip link set lo up && exec "$@"', "sh", sys.executable, *sys.argv]
        r = subprocess.run(cmd, env=env, timeout=600)
        if r.returncode != 0:
            raise TestFailure(f"capture case in its own network namespace failed (rc {r.returncode})")
        print("capture case passed in its own network namespace")
        return
    check(shutil.which("tcpdump") is not None, "tcpdump is not installed (deploy/setup.sh installs it)")
    sec_dir = make_material(s, os.path.join(s.work, "sec"), "acquisition:acquisition", "compensation:compensation",
                            "identification-uniform-field:identifier", "recorder:observer")
    data, hit_cal, n_cal, hit_t, n_t = capture_run(s, "plain", None)
    check(len(data) > 100000 and hit_cal >= n_cal // 2 and hit_t >= n_t // 2,
          f"control: the unsecured capture ({len(data)} bytes) should show the values: "
          f"E/F {hit_cal}/{n_cal}, tensors {hit_t}/{n_t}")
    control = f"unsecured capture ({len(data)} bytes) holds {hit_cal}/{n_cal} E/F and {hit_t}/{n_t} tensor values"
    s.domain = str(int(s.domain) + 1)
    data, hit_cal, n_cal, hit_t, n_t = capture_run(s, "secure", sec_dir)
    check(len(data) > 100000, f"secured capture too small ({len(data)} bytes): nothing captured?")
    check(hit_cal == 0 and hit_t == 0, f"plaintext in the secured capture: E/F {hit_cal}/{n_cal}, tensors {hit_t}/{n_t}")
    print(f"{control}; secured capture ({len(data)} bytes) holds 0 of {n_cal} E/F "
          f"and 0 of {n_t} tensor values")


def case_calibration_attacks(s):
    comp = s.start("compensation", "magtensor-compensation", "compensation.xml")
    rec = s.recorder("recorder", "--timeout-ms", "90000")
    rec.wait_log(r"event=tensor_writer_matched", 40)
    comp.wait_log(r"event=state state=running", 40)
    attacks = [("huge-e", ["--e", "1e300"], "calibration_out_of_bounds"),
               ("kind-none", ["--kind", "0"], "calibration_kind"),
               ("kind-unknown", ["--kind", "7"], "calibration_kind"),
               ("version-max", ["--version", "max"], "calibration_version")]
    for name, extra, reason in attacks:
        mark = len(comp.lines)
        p = start_inject(s, name, "--match-wait-ms", "10000", "--readers", "2", *extra)
        check(p.wait_exit(60) == 0 and p.json()["matched"] >= 2, f"{name}: injector did not reach the readers")
        comp.wait_log(rf"event=calibration_rejected reason={reason} ", 20, mark)
    check(not any("event=calibration_applied" in l for l in comp.lines), "an injected calibration was applied")
    check(rec.p.poll() is None, f"the recorder died on an injected calibration; log {rec.log_path}")
    # A legitimate identifier still gets its calibration in (the 2^64-1 lock-out is gone).
    ident = s.start("identification", "magtensor-identification", "identification-uniform-field.xml")
    ident.wait_log(r"event=identifier_ready", 40)
    acq = s.acquisition("acquisition", "--wait-readers", "2")
    check(acq.wait_exit(120) == 0, "acquisition failed")
    m, _ = comp.wait_log(r"event=calibration_applied version=(\d+) method=uniform-field", 30)
    check(rec.wait_exit(90) == 0, f"recorder failed; log {rec.log_path}")
    j = rec.json()
    check(j["met"] and str(m.group(1)) in j["versions"], f"legitimate calibration not used: {j['versions']}")
    for p in (comp, ident):
        check(p.stop() == 0, f"{p.name} did not stop cleanly")
    print(f"4 injected calibrations refused with their reasons; recorder alive; legitimate version {m.group(1)} applied")


def case_calibration_persisted(s):
    state = os.path.join(s.work, "compensation.state")
    comp = s.start("compensation", "magtensor-compensation", "compensation.xml", "--state-file", state)
    ident = s.start("identification", "magtensor-identification", "identification-uniform-field.xml")
    comp.wait_log(r"event=calibration_state_absent", 40)
    ident.wait_log(r"event=identifier_ready", 40)
    acq = s.acquisition("acquisition-1", "--wait-readers", "2")
    check(acq.wait_exit(120) == 0, "acquisition-1 failed")
    version = comp.wait_log(r"event=calibration_applied version=(\d+) ", 30)[0].group(1)
    check(os.path.exists(state), "no state file written")
    # Every process stops; only the compensator comes back, no identifier anywhere.
    for p in (comp, ident):
        check(p.stop() == 0, f"{p.name} did not stop cleanly")
    comp2 = s.start("compensation-2", "magtensor-compensation", "compensation.xml", "--state-file", state)
    comp2.wait_log(rf"event=calibration_restored version={version} ", 40)
    rec = s.recorder("recorder", "--timeout-ms", "90000")
    rec.wait_log(r"event=tensor_writer_matched", 40)
    acq2 = s.acquisition("acquisition-2", "--wait-readers", "1")
    check(acq2.wait_exit(120) == 0, "acquisition-2 failed")
    check(rec.wait_exit(90) == 0, f"recorder failed; log {rec.log_path}")
    j = rec.json()
    check(j["versions"] == {version: 650}, f"restarted without an identifier: {j['versions']}")
    check(comp2.stop() == 0, "compensation-2 did not stop cleanly")
    # A corrupt file is refused with a reason; the compensator starts uncalibrated.
    with open(state, "r+b") as f:
        f.seek(-10, 2)
        b = f.read(1)
        f.seek(-10, 2)
        f.write(bytes([b[0] ^ 0x55]))
    comp3 = s.start("compensation-3", "magtensor-compensation", "compensation.xml", "--state-file", state)
    comp3.wait_log(r"event=calibration_state_refused .*checksum", 40)
    comp3.wait_log(r"event=state state=running", 20)
    check(not any("event=calibration_restored" in l for l in comp3.lines), "a corrupt file was applied")
    check(comp3.stop() == 0, "compensation-3 did not stop cleanly")
    # The identifier keeps its last calibration too: restarted alone, it publishes it again for
    # a new compensator without a state file, and numbers its next one above it.
    id_state = os.path.join(s.work, "identification.state")
    ident2 = s.start("identification-2", "magtensor-identification", "identification-uniform-field.xml",
                     "--state-file", id_state)
    ident2.wait_log(r"event=identifier_ready", 40)
    acq3 = s.acquisition("acquisition-3", "--wait-readers", "1")
    check(acq3.wait_exit(120) == 0, "acquisition-3 failed")
    v_id = ident2.wait_log(r"event=calibration_published version=(\d+) ", 30)[0].group(1)
    check(ident2.stop() == 0, "identification-2 did not stop cleanly")
    ident3 = s.start("identification-3", "magtensor-identification", "identification-uniform-field.xml",
                     "--state-file", id_state)
    ident3.wait_log(rf"event=calibration_restored version={v_id} ", 40)
    comp4 = s.start("compensation-4", "magtensor-compensation", "compensation.xml")
    comp4.wait_log(rf"event=calibration_applied version={v_id} ", 40)
    for p in (comp4, ident3):
        check(p.stop() == 0, f"{p.name} did not stop cleanly")
    print(f"restarted compensator resumed with version {version} (650/650) without an identifier; corrupt file "
          f"refused; restarted identifier republished version {v_id}")


def case_bad_inputs(s):
    """Replays that used to exit 0 with nothing published now fail; a CR-only file replays fully."""
    empty = os.path.join(s.work, "empty.csv")
    open(empty, "w").close()
    rejected = os.path.join(s.work, "rejected.csv")
    with open(rejected, "w") as f:
        f.write("1,2,not-a-sample\n" * 5)
    record = os.path.join(s.work, "recorded.csv")
    acq0 = s.acquisition("acquisition-record", "--record", record, "--truth", "false")
    check(acq0.wait_exit(120) == 0, "recording run failed")
    with open(record) as f:
        lines = [l for l in f.read().splitlines() if l and not l.startswith("#")]
    cr_only = os.path.join(s.work, "cr-only.csv")
    with open(cr_only, "w", newline="") as f:
        f.write("\r".join(lines[:11]) + "\r")  # header + 10 samples, CR line ends only
    for name, path, rc_ok, pattern in (("empty", empty, False, r"event=no_samples"),
                                       ("all-rejected", rejected, False, r"event=no_samples .*rejected=5"),
                                       ("directory", s.work, False, r"is a directory"),
                                       ("cr-only", cr_only, True, r"event=source_exhausted published=10 rejected=0")):
        p = s.start(f"acquisition-{name}", "magtensor-acquisition", "acquisition.xml", "--source", "csv",
                    "--csv", path, "--pace", "fast")
        rc = p.wait_exit(60)
        check((rc == 0) == rc_ok, f"{name}: exit code {rc}; log {p.log_path}")
        p.wait_log(pattern, 5)
    print("empty, all-rejected and directory inputs exit non-zero naming the problem; CR-only file: 10/10 samples")


def case_output_files(s):
    """Output files (safe_file.hpp): a planted symlink, another user's file or a planted directory
    symlink is refused naming the file and left untouched; normal outputs are written, and a
    re-run replaces our own."""
    victim = os.path.join(s.work, "victim.txt")
    with open(victim, "w") as f:
        f.write("precious\n")
    victim_dir = os.path.join(s.work, "victim-dir")
    os.makedirs(victim_dir)

    def planted(name, target=victim):
        p = os.path.join(s.work, name)
        os.symlink(target, p)
        return p

    def refused(p, pattern, timeout=60):
        rc = p.wait_exit(timeout)
        check(rc not in (0, None), f"{p.name}: exit code {rc}, expected a refusal; log {p.log_path}")
        p.wait_log(pattern, 5)

    refused(s.acquisition("acquisition-symlink", "--record", planted("record.csv"), "--truth", "false"),
            r"event=fatal error=\"output file '[^']*/record\.csv': is a symlink; refusing to write through it")
    # The recorder opens --out before recording: refused at once, not after its 60 s timeout.
    t0 = time.monotonic()
    refused(s.start("recorder-symlink", "magtensor-recorder", "recorder.xml", "--out", planted("tensors.csv"),
                    "--timeout-ms", "60000"), r"output file '[^']*/tensors\.csv': is a symlink", 30)
    check(time.monotonic() - t0 < 30, "recorder refused --out only after recording")
    rec_dir = os.path.join(s.work, "rec")
    os.makedirs(rec_dir)
    os.symlink(victim, os.path.join(rec_dir, "tensor.jsonl"))
    refused(s.start("record-symlink-file", "magtensor-record", "record.xml", "--out", rec_dir, "--topics", "tensor",
                    "--duration-ms", "20000"), r"output file '[^']*/rec/tensor\.jsonl': is a symlink")
    refused(s.start("record-symlink-dir", "magtensor-record", "record.xml", "--out", planted("rec-link", victim_dir),
                    "--topics", "tensor", "--duration-ms", "20000"),
            r"output directory '[^']*/rec-link': is a symlink; refusing to write into it")
    # Unit files: magtensor-launch --systemd into a directory with a planted unit name.
    units = os.path.join(s.work, "units")
    os.makedirs(units)
    os.symlink(victim, os.path.join(units, "magtensor.target"))
    r = subprocess.run([os.path.join(s.bin, "magtensor-launch"), "--systemd", units,
                        os.path.join(s.src, "deploy", "hosts", "single-host.xml")],
                       capture_output=True, text=True, timeout=60)
    check(r.returncode == 1 and "magtensor.target': is a symlink" in r.stderr,
          f"launch --systemd through a planted unit symlink: rc {r.returncode}, {r.stderr.strip()}")
    if os.geteuid() == 0:  # a file of another user (root may give one away; the isolated runner is root)
        theirs = os.path.join(s.work, "theirs.csv")
        with open(theirs, "w") as f:
            f.write("theirs\n")
        os.chown(theirs, 65534, 65534)
        refused(s.acquisition("acquisition-theirs", "--record", theirs, "--truth", "false"),
                r"output file '[^']*/theirs\.csv': belongs to uid 65534")
        with open(theirs) as f:
            check(f.read() == "theirs\n", "another user's file was changed")
    with open(victim) as f:
        check(f.read() == "precious\n", "the symlink target was changed")
    check(os.listdir(victim_dir) == [], f"files written into the planted directory: {os.listdir(victim_dir)}")
    # Normal outputs still work, and a re-run replaces our own file (not appended).
    good = os.path.join(s.work, "good.csv")
    sizes = []
    for run in range(2):
        acq = s.acquisition(f"acquisition-record-{run}", "--record", good, "--truth", "false")
        check(acq.wait_exit(120) == 0, f"recording run {run} failed; log {acq.log_path}")
        with open(good) as f:
            text = f.read()
        check(text.count("# recorded by") == 1, f"run {run}: {text.count('# recorded by')} headers in {good}")
        sizes.append(len(text))
    check(sizes[0] == sizes[1] and sizes[0] > 1000, f"record file sizes {sizes}")
    rec = s.start("recorder-good", "magtensor-recorder", "recorder.xml", "--out", os.path.join(s.work, "t.csv"),
                  "--timeout-ms", "500")
    rec.wait_exit(60)
    with open(os.path.join(s.work, "t.csv")) as f:
        check(f.readline().startswith("sequence"), "recorder CSV header missing")
    print("planted symlinks (record, --out, ROLE.jsonl, recording directory, unit file) and another user's file "
          f"refused naming the file, targets untouched; {sizes[0]}-byte record file written and replaced")


def case_supervisor_shm(s):
    """magtensor-launch removes the shared memory a SIGKILLed component left (fastdds shm clean)."""
    deploy = os.path.join(s.src, "deploy")
    manifest = os.path.join(s.work, "host.xml")
    with open(manifest, "w") as f:
        f.write(f"""<?xml version="1.0"?>
<magtensor_host name="shmtest">
  <dds domain="{s.domain}" qos_file="{deploy}/qos/magtensor.xml" participant_profile="magtensor_participant_loopback"/>
  <restart limit="3" window_s="60" backoff_ms="200" backoff_max_ms="400" stop_timeout_ms="5000"/>
  <component name="compensation" config="{deploy}/config/compensation.xml" restart="always"/>
</magtensor_host>
""")
    sup = Proc("launch", [os.path.join(s.bin, "magtensor-launch"), manifest], s.work)
    s.procs.append(sup)
    sup.wait_log(r"event=shm_cleaned .*reason=start", 60)
    m, i = sup.wait_log(r"event=component_started name=compensation .*pid=(\d+)", 60)
    pid = int(m.group(1))
    segments = set()
    deadline = time.monotonic() + 60
    while not segments and time.monotonic() < deadline:  # the participant maps its segment
        try:
            with open(f"/proc/{pid}/maps") as f:
                segments = {os.path.basename(l.split()[-1]) for l in f if "/dev/shm/fastrtps_" in l}
        except OSError:
            pass
        time.sleep(0.1)
    check(segments, f"compensation (pid {pid}) mapped no Fast DDS shared memory")
    os.kill(pid, 9)
    m, _ = sup.wait_log(r"event=shm_cleaned .*reason=\"compensation signal 9.*zombie_segments=(\d+)", 60, i)
    check(int(m.group(1)) >= 1, f"no zombie segment cleaned: {m.group(0)}")
    left = {f for f in segments if os.path.exists(os.path.join("/dev/shm", f))}
    check(not left, f"segments of the killed component still in /dev/shm: {left}")
    sup.wait_log(r"event=component_started name=compensation", 60, i + 1)
    sup.p.send_signal(15)
    check(sup.wait_exit(30) == 0, f"supervisor did not stop cleanly; log {sup.log_path}")
    print(f"killed component's {len(segments)} mapped shared-memory files removed by the supervisor "
          f"({m.group(0).split('zombie_segments=')[1]} zombie segments)")


def case_status_identity(s):
    """Security mode: each component writes only its own status. An identity may publish status
    only in the partition of its own name (permissions), and the monitor believes a status only
    when the name it carries is its writer's partition: a valid identity cannot pass a status off
    as another component's."""
    sec_dir = make_material(s, os.path.join(s.work, "sec"), "compensation:compensation", "monitor:observer",
                            "recorder:observer")
    prof = ["--participant-profile", SECURE_PROFILE]
    mon = s.start("monitor", "magtensor-monitor", "monitor.xml", *secure(s, sec_dir, "monitor"), *prof)
    comp = s.start("compensation", "magtensor-compensation", "compensation.xml", *secure(s, sec_dir, "compensation"),
                   *prof)
    mon.wait_log(r"event=component_status name=compensation .*state=running", 120)  # secure discovery is slow

    def inject_status(name, *extra):
        p = start_inject(s, name, "--what", "status", "--readers", "2", "--match-wait-ms", "60000", "--count", "10",
                         *extra, *prof)
        return p

    # Control: the recorder identity's own status reaches the monitor and is shown.
    ok = inject_status("inject-own-status", "--name", "recorder", "--claim", "recorder", *secure(s, sec_dir, "recorder"))
    check(ok.wait_exit(120) == 0 and ok.json()["matched"] == 2, f"own status not delivered: {ok.stdout}; {ok.log_path}")
    mon.wait_log(r"event=component_status name=recorder .*state=error", 30)
    # Its status claiming to be the compensation, from its own partition: delivered, refused.
    spoof = inject_status("inject-claims-compensation", "--name", "recorder", "--claim", "compensation",
                          *secure(s, sec_dir, "recorder"))
    check(spoof.wait_exit(120) == 0 and spoof.json()["matched"] == 2, f"spoof not delivered: {spoof.stdout}")
    mon.wait_log(r"event=status_refused claimed=compensation .*status partition of 'recorder'", 30)
    # Writing in the compensation's partition (named compensation, identity recorder): the
    # identity's permissions refuse the status writer itself.
    other = inject_status("inject-in-compensation-partition", "--name", "compensation", "--claim", "compensation",
                          *secure(s, sec_dir, "recorder"))
    rc = other.wait_exit(120)
    check(rc != 0, f"the recorder identity created a status writer in the compensation's partition (rc {rc})")
    other.wait_log(r"cannot create a DataWriter on topic 'magtensor/status'", 5)
    # The compensation's own status is still believed, and no "compensation state=error" was shown.
    n = len(mon.lines)
    mon.wait_log(r"event=component_status name=compensation .*state=running", 30, n)
    bad = [l for l in mon.lines if "name=compensation" in l and "state=error" in l]
    check(not bad, f"the monitor showed an impersonated compensation status: {bad[:2]}")
    for p in (comp, mon):
        check(p.stop() == 0, f"{p.name} did not stop cleanly; log {p.log_path}")
    print("secured: the recorder identity's own status shown; its status claiming 'compensation' refused by the "
          "monitor (status_refused); a status writer in the compensation's partition refused by its permissions")


def case_refusal_episodes(s):
    """A saturated or flapping sensor floods nothing: the compensator counts every refused sample
    (ComponentStatus), logs one warning per episode (one array's refused samples until 100 valid
    ones in a row, the default <refusal_log quiet_samples>) naming topic, field, value and limits,
    and one samples_resumed line with how many were refused and how many valid samples came
    between them when the quiet run ends it; an episode still open at stop is summed up. Every
    valid sample, inside the episodes too, is compensated and published."""
    mon = s.start("monitor", "magtensor-monitor", "monitor.xml")
    comp = s.start("compensation", "magtensor-compensation", "compensation.xml")
    mon.wait_log(r"event=component_status name=compensation .*state=running", 30)
    # Constant readings on every sensor and axis (G' = 0): 1e3 nT is valid, the others beyond the
    # 1e6 nT field full scale (compensation.xml's default). The injector paces itself to the
    # compensator's acknowledgments, and each run starts once the status counted the one before.
    # (name, value, count, value of every second sample or None, valid samples in the run)
    runs = [("good-1", "1000", 20, None, 20),
            ("saturated-1", "2e6", 1000, None, 0),
            ("good-2", "1000", 20, None, 20),        # shorter than the quiet run: inside the episode
            ("saturated-2", "-5e6", 300, None, 0),   # the same episode: no new warning
            ("good-3", "1000", 100, None, 100),      # the quiet run: ends it (1300 refused, 20 between)
            ("flapping", "1000", 400, "3e6", 200),   # good, bad, good, bad...: one episode
            ("good-4", "1000", 100, None, 100),      # ends it (200 refused, 199 between)
            ("saturated-3", "-4e6", 50, None, 0)]    # still open at stop
    sent = good = 0
    status = r"event=component_status name=compensation .* received={} published={} rejected={} "
    for name, e, n, other, valid in runs:
        mark = len(mon.lines)
        extra = ("--every-other", other) if other else ()
        p = start_inject(s, name, "--what", "raw", "--e", e, *extra, "--count", str(n), "--match-wait-ms", "20000")
        check(p.wait_exit(90) == 0 and p.json() == {"matched": 1, "acked": True},
              f"{name}: not every sample reached the compensator: {p.stdout}; log {p.log_path}")
        sent += n
        good += valid
        mon.wait_log(status.format(sent, good, sent - good), 30, mark)
    expect = {"samples_resumed": [(1300, 20), (200, 199)], "samples_still_refused": [(50, 0)]}
    check(comp.stop() == 0, f"compensation did not stop cleanly; log {comp.log_path}")
    warn = re.compile(r"level=warn .*event=sample_rejected topic=magtensor/raw_array_sample array_id=1 sequence=\d+ "
                      r"reason=sample_out_of_range field=raw\[0\]\.x value=(\S+) min=-1000000 max=1000000 detail=")
    warnings = [float(m.group(1)) for m in map(warn.search, comp.lines) if m]
    check(warnings == [2e6, 3e6, -4e6], f"expected one warning per episode naming field, value and limits, got "
          f"{warnings}; log {comp.log_path}")
    for event, want in expect.items():
        rx = re.compile(rf"event={event} topic=magtensor/raw_array_sample array_id=1 (?:sequence=\d+ )?refused=(\d+) "
                        r"interleaved_valid=(\d+)")
        got = [(int(m.group(1)), int(m.group(2))) for m in map(rx.search, comp.lines) if m]
        check(got == want, f"{event}: (refused, interleaved valid) {got}, expected {want}; log {comp.log_path}")
    logged = [l for l in comp.lines if "event=sample_rejected" in l]
    check(len(logged) == 3, f"{len(logged)} refusal lines for 3 episodes of 1550 refusals: {logged[:5]}")
    m, _ = comp.wait_log(r"event=compensation_stopped received=(\d+) published=(\d+) rejected=(\d+)", 5)
    check(m.groups() == (str(sent), str(good), str(sent - good)),
          f"compensator counters {m.groups()}, expected {sent}/{good}/{sent - good}")
    last = [l for l in mon.lines if "event=component_status name=compensation" in l][-1]
    check(f"rejected.sample_out_of_range={sent - good} " in last, f"status does not count every refusal: {last}")
    check(mon.stop() == 0, "monitor did not stop cleanly")
    print(f"{sent - good} refused samples (saturated, flapping) in 3 episodes: 3 warnings (field, value, limits), "
          f"samples_resumed (refused, interleaved valid) (1300, 20) and (200, 199), samples_still_refused 50 at stop; "
          f"all {good} valid samples published; status counts {sent - good}")


CASES = {"calibration_persisted": case_calibration_persisted, "bad_inputs": case_bad_inputs,"secured_pipeline": case_secured_pipeline, "capture": case_capture,
         "calibration_attacks": case_calibration_attacks, "output_files": case_output_files,
         "supervisor_shm": case_supervisor_shm, "status_identity": case_status_identity,
         "refusal_episodes": case_refusal_episodes}


def make_session(opts):
    # A fresh work folder (a rerun must not find an earlier run's state files), except inside
    # the capture case's namespace, where the outer run owns it.
    if os.path.exists(opts.work) and os.environ.get("MAGTENSOR_IN_NETNS") != "1":
        shutil.rmtree(opts.work)
    return mp_harness.Session(opts)


if __name__ == "__main__":
    sys.exit(mp_harness.run_cases(CASES, make_session))
