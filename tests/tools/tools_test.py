#!/usr/bin/env python3
"""Tests of the topic tools magtensor-echo, magtensor-record and magtensor-replay (and
magtensor-report when given), on loopback in the test's own DDS domain, with the real processes.

  errors        --help; unknown topic, bad option values, unreadable or malformed recordings:
                a clear message naming what is wrong and a non-zero exit code
  echo          JSON lines and table output of a live run; --count, --array-id, --rate
  record_replay a run recorded (raw samples, navigation, tensors) and replayed into a fresh
                compensator: the tensors equal the recorded ones; --rate scales the timing; a
                bad line is reported by file and line and the good lines are still replayed
  wait_readers  the acquisition's --wait-readers per topic: truth-only and navigation-only
                readers get every sample from sequence 0

usage: tools_test.py CASE --bin DIR --source DIR --domain N --work DIR
"""
import json
import os
import shlex
import shutil
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "multiprocess"))
sys.path.insert(0, os.path.join(HERE, "..", "..", "components", "tools"))
from magtensor_launch import Proc, check  # noqa: E402
import mp_harness  # noqa: E402


class Session(mp_harness.Session):
    """mp_harness.Session whose start() puts a tool's positional argument (TOPIC, DIR) first."""

    def start(self, name, exe, config, *extra):
        args = [os.path.join(self.o.bin, exe), *self.positional(extra), "--config", os.path.join(self.cfg, config),
                "--domain", str(self.o.domain), *self.options(extra)]
        return self.add(Proc(name, args, self.o.work))

    @staticmethod
    def positional(extra):
        return [a for a in extra[:1] if not a.startswith("-")]

    @staticmethod
    def options(extra):
        return list(extra[1:]) if extra and not extra[0].startswith("-") else list(extra)

    def run(self, name, args, timeout=30):
        p = self.add(Proc(name, [os.path.join(self.o.bin, args[0]), *args[1:]], self.o.work))
        return p, p.wait_exit(timeout)


def ok(p, rc):
    check(rc == 0, f"{p.name} exited with {rc}; log: {p.log_path}")


def read_jsonl(path):
    with open(path) as f:
        lines = f.read().splitlines()
    return json.loads(lines[0]), [json.loads(l) for l in lines[1:] if l]


def case_errors(s):
    for tool in ("magtensor-echo", "magtensor-record", "magtensor-replay"):
        p, rc = s.run(tool + "-help", [tool, "--help"])
        check(rc == 0 and "usage: " + tool in p.stdout and "--config FILE" in p.stdout, f"{tool} --help: {p.stdout!r}")
    p, rc = s.run("report-help", ["magtensor-report", "--help"])
    check(rc == 0 and "usage: magtensor-report" in p.stdout, f"magtensor-report --help: {p.stdout!r}")
    cases = [
        ("echo-bad-topic", ["magtensor-echo", "tensors"], 2, r"unknown topic 'tensors'; known: raw_sample, navigation"),
        ("echo-no-topic", ["magtensor-echo"], 2, r"expected one TOPIC"),
        ("echo-bad-format", ["magtensor-echo", "tensor", "--format", "xml"], 2, r"--format 'xml': expected json or table"),
        ("echo-array-status", ["magtensor-echo", "status", "--array-id", "1"], 2, r"topic 'status' has no array_id key"),
        ("echo-bad-count", ["magtensor-echo", "tensor", "--count", "x"], 2, r"--count"),
        ("record-no-out", ["magtensor-record"], 2, r"--out DIR is required"),
        ("record-bad-topic", ["magtensor-record", "--out", os.path.join(s.o.work, "r"), "--topics", "tensor,bogus"], 2,
         r"--topics: unknown topic 'bogus'"),
        ("replay-missing", ["magtensor-replay", os.path.join(s.o.work, "nowhere")], 2, r"nowhere' is not a directory"),
        ("record-unwritable", ["magtensor-record", "--out", os.path.join(s.o.work, "a-file", "rec")], 1,
         r"output directory '.*a-file/rec': cannot create or use: Not a directory"),
    ]
    with open(os.path.join(s.o.work, "a-file"), "w") as f:
        f.write("not a directory\n")
    bad_header = os.path.join(s.o.work, "bad-header")
    os.makedirs(bad_header, exist_ok=True)
    with open(os.path.join(bad_header, "tensor.jsonl"), "w") as f:
        f.write('{"magtensor_recording":1,"role":"tensor","type":"magtensor::msg::Calibration"}\n')
    cases.append(("replay-bad-header", ["magtensor-replay", bad_header], 2,
                  r"tensor\.jsonl:1: not a magtensor recording header for role 'tensor'"))
    unreadable = os.path.join(s.o.work, "unreadable")
    os.makedirs(unreadable, exist_ok=True)
    with open(os.path.join(unreadable, "status.jsonl"), "w") as f:
        f.write("")
    cases.append(("replay-empty", ["magtensor-replay", unreadable], 2, r"status\.jsonl:1: empty file"))
    for name, args, want_rc, pattern in cases:
        p, rc = s.run(name, args + ["--domain", str(s.o.domain)])
        check(rc == want_rc, f"{name}: exit {rc}, expected {want_rc}; log: {p.log_path}")
        p.wait_log(pattern, 5)
    # On a terminal (a pseudo-terminal from script(1)) the recorder shows its progress.
    rec = [os.path.join(s.o.bin, "magtensor-record"), "--out", os.path.join(s.o.work, "tty"), "--topics", "tensor,status",
           "--duration-ms", "1500", "--domain", str(s.o.domain)]
    p, rc = s.run("record-tty", [shutil.which("script"), "-qec", " ".join(shlex.quote(a) for a in rec), "/dev/null"])
    check(rc == 0 and "recording 1 s: tensor=0 status=0" in p.stdout, f"record on a terminal: {p.stdout[-300:]!r}")
    print(f"--help of 4 tools; {len(cases)} bad inputs refused with a message and a non-zero exit code; "
          "record shows progress on a terminal")


def case_echo(s):
    comp = s.start("compensation", "magtensor-compensation", "compensation.xml")
    comp.wait_log(r"event=state state=running", 30)
    js = s.start("echo-json", "magtensor-echo", "echo.xml", "tensor", "--count", "650", "--array-id", "1",
                 "--timeout-ms", "120000")
    tb = s.start("echo-table", "magtensor-echo", "echo.xml", "raw_sample", "--format", "table", "--count", "5")
    other = s.start("echo-other-array", "magtensor-echo", "echo.xml", "tensor", "--array-id", "7")
    slow = s.start("echo-rate", "magtensor-echo", "echo.xml", "magtensor/tensor", "--rate", "2")
    for p in (js, other, slow):
        p.wait_log(r"event=matched writers=1", 30)  # the compensator's tensor writer
    tb.wait_log(r"event=echo_started", 30)
    t0 = time.monotonic()
    acq = s.start("acquisition", "magtensor-acquisition", "acquisition.xml", "--pace", "fast",
                  "--wait-readers", "2")  # compensation + echo-table
    ok(acq, acq.wait_exit(120))
    ok(js, js.wait_exit(60))
    ok(tb, tb.wait_exit(30))
    elapsed = time.monotonic() - t0
    lines = [json.loads(l) for l in js.stdout.splitlines()]
    check(len(lines) == 650, f"--count 650 printed {len(lines)} lines")
    check([l["sequence_number"] for l in lines] == list(range(650)), "JSON lines are not sequences 0..649 in order")
    check(all(l["array_id"] == 1 and len(l["raw_gradient"]["m"]) == 9 and "calibration_method" in l for l in lines),
          "JSON lines lack the IDL members")
    rows = tb.stdout.splitlines()
    check(len(rows) == 6, f"table: expected a header and 5 rows, got {len(rows)}")
    header = rows[0].split("\t")
    check("/raw/0/x" in header and "/sequence_number" in header and "/phase" in header, f"table header {header}")
    seq_col = header.index("/sequence_number")
    check([r.split("\t")[seq_col] for r in rows[1:]] == ["0", "1", "2", "3", "4"], "table rows are not sequences 0..4")
    for p in (other, slow):
        ok(p, p.stop())
    check(other.stdout == "", f"--array-id 7 printed tensors of array 1: {other.stdout[:200]!r}")
    n_slow = len(slow.stdout.splitlines())
    # 650 tensors arrived within `elapsed` seconds; at most 2 per second may be printed.
    check(1 <= n_slow <= 2 * elapsed + 1, f"--rate 2 printed {n_slow} tensors in {elapsed:.1f} s")
    ok(comp, comp.stop())
    print(f"echo: 650 JSON lines in sequence order (--count, --array-id 1), table header + 5 rows, "
          f"--array-id 7 printed none, --rate 2 printed {n_slow} in {elapsed:.1f} s")


def case_record_replay(s):
    rec_dir = os.path.join(s.o.work, "recording")
    # --pace fast: a fast replay, so the compensator waits (bounded) for the tensor recorder
    # instead of overrunning its history when the machine is loaded.
    comp = s.start("compensation", "magtensor-compensation", "compensation.xml", "--pace", "fast")
    comp.wait_log(r"event=state state=running", 30)
    rec = s.start("record", "magtensor-record", "record.xml", "--out", rec_dir,
                  "--topics", "raw_sample,navigation,tensor", "--until", "tensor=650", "--timeout-ms", "120000")
    rec.wait_log(r"event=matched topic=tensor writers=1", 30)
    comp.wait_log(r"event=endpoint_matched topic=magtensor/tensor side=writer readers=1 ", 30)
    acq = s.start("acquisition", "magtensor-acquisition", "acquisition.xml", "--pace", "fast", "--truth", "false",
                  "--wait-readers", "raw_sample=2,navigation=1")  # compensation + record; record
    ok(acq, acq.wait_exit(120))
    ok(rec, rec.wait_exit(60))
    ok(comp, comp.stop())
    hdr, raws = read_jsonl(os.path.join(rec_dir, "raw_sample.jsonl"))
    check(hdr["type"] == "magtensor::msg::RawArraySample" and hdr["units"]["raw"].startswith("nT"),
          f"raw_sample header lacks type or units: {hdr}")
    _, navs = read_jsonl(os.path.join(rec_dir, "navigation.jsonl"))
    _, tensors = read_jsonl(os.path.join(rec_dir, "tensor.jsonl"))
    check(len(raws) == len(navs) == len(tensors) == 650, f"recorded {len(raws)} raw, {len(navs)} nav, {len(tensors)} tensors")

    def strip(ts):
        out = {}
        for t in ts:
            t = dict(t["sample"])
            t.pop("compensation_timestamp_ns")
            out[t["sequence_number"]] = t
        return out
    original = strip(tensors)
    span_s = (raws[-1]["t_ns"] - raws[0]["t_ns"]) / 1e9

    # Replay 1: as fast as acknowledged into a fresh compensator.
    def replay(name, *opts, recording=rec_dir, expect_rc=0, expect_tensors=650, tty=False):
        pace = ("--pace", "fast") if "0" == dict(zip(opts[::2], opts[1::2])).get("--rate") else ()
        comp = s.start(f"compensation-{name}", "magtensor-compensation", "compensation.xml", *pace)
        comp.wait_log(r"event=state state=running", 30)
        out = os.path.join(s.o.work, name)
        r = s.start(f"record-{name}", "magtensor-record", "record.xml", "--out", out, "--topics", "tensor",
                    "--until", f"tensor={expect_tensors}", "--timeout-ms", "120000")
        r.wait_log(r"event=matched topic=tensor writers=1", 30)
        # The compensator's own view too: a reader can see the writer before the writer sees
        # it, and what the writer sends before that is never delivered (VOLATILE).
        comp.wait_log(r"event=endpoint_matched topic=magtensor/tensor side=writer readers=1 ", 30)
        t0 = time.monotonic()
        args = [os.path.join(s.o.bin, "magtensor-replay"), recording, "--config", os.path.join(s.cfg, "replay.xml"),
                "--domain", str(s.o.domain), "--participant-profile", "magtensor_participant_loopback",
                "--topics", "raw_sample,navigation", "--wait-readers", "raw_sample=1", *opts]
        if tty:  # on a terminal (a pseudo-terminal from script(1)) replay shows its progress
            args = ["script", "-qec", " ".join(shlex.quote(a) for a in args), "/dev/null"]
        rp = Proc(f"replay-{name}", args, s.o.work)
        s.procs.append(rp)
        rc = rp.wait_exit(180)
        elapsed = time.monotonic() - t0
        check(rc == expect_rc, f"replay {name} exited {rc}, expected {expect_rc}; log {rp.log_path}")
        ok(r, r.wait_exit(60))
        ok(comp, comp.stop())
        return rp, strip(read_jsonl(os.path.join(out, "tensor.jsonl"))[1]), elapsed

    rp, fast, _ = replay("fast", "--rate", "0", tty=True)
    check("replay 1300/1300 (100 %)" in rp.stdout, f"no progress on the terminal: {rp.stdout[-300:]!r}")
    check(fast == original, f"replayed tensors differ: {sum(1 for k in original if fast.get(k) != original[k])} of 650")
    # Replay 2: at a quarter of the recorded rate it takes about 4x the recorded span.
    _, slow, elapsed = replay("quarter", "--rate", "0.25")
    check(slow == original, "tensors of the rate-0.25 replay differ")
    check(elapsed >= 4 * span_s * 0.95, f"--rate 0.25 took {elapsed:.2f} s for a {span_s:.2f} s recording")
    # Replay 3: a recording with a bad line: named by file and line, the other 649 samples replayed.
    bad_dir = os.path.join(s.o.work, "bad-recording")
    os.makedirs(bad_dir, exist_ok=True)
    for t in ("raw_sample", "navigation"):
        with open(os.path.join(rec_dir, t + ".jsonl")) as f:
            lines = f.read().splitlines()
        if t == "raw_sample":
            bad = json.loads(lines[11])
            del bad["sample"]["raw"]
            lines[11] = json.dumps(bad)  # line 12 of the file: sequence 10
        with open(os.path.join(bad_dir, t + ".jsonl"), "w") as f:
            f.write("\n".join(lines) + "\n")
    rp, partial, _ = replay("bad", "--rate", "0", recording=bad_dir, expect_rc=4, expect_tensors=649)
    rp.wait_log(r"raw_sample\.jsonl:12: missing member 'raw'", 5)
    check(sorted(partial) == [k for k in range(650) if k != 10], "good lines around the bad one were not all replayed")
    check(all(partial[k] == original[k] for k in partial), "tensors of the partial replay differ")
    print(f"recorded 650 raw/navigation/tensor samples ({span_s:.2f} s); replays: fast 650/650 equal, "
          f"rate 0.25 in {elapsed:.2f} s 650/650 equal, bad line 12 named and 649/649 others equal")


def png_size(path):
    with open(path, "rb") as f:
        head = f.read(24)
    check(head[:8] == b"\x89PNG\r\n\x1a\n" and head[12:16] == b"IHDR", f"{path} is not a PNG")
    return int.from_bytes(head[16:20], "big"), int.from_bytes(head[20:24], "big")


def case_report(s):
    """magtensor-report renders a recording of a full run (tensors, truth, calibration, target
    estimates): every figure a PNG of sensible size, linked from index.html, its plotted values
    those of the recording; malformed recordings are refused naming file and line."""
    rec_dir = os.path.join(s.o.work, "recording")
    loc = s.start("localisation", "magtensor-localisation", "localisation.xml")
    comp = s.start("compensation", "magtensor-compensation", "compensation.xml")
    ident = s.start("identification", "magtensor-identification", "identification-sensor-level.xml")
    rec = s.start("record", "magtensor-record", "record.xml", "--out", rec_dir,
                  "--topics", "tensor,truth,calibration,target_estimate")
    loc.wait_log(r"event=tensor_writer_matched", 30)
    ident.wait_log(r"event=identifier_ready", 30)
    rec.wait_log(r"event=matched topic=tensor writers=1", 30)
    # Every sample recorded needs both sides of its match: the compensator's tensor writer has
    # matched the localiser and the recorder, the localiser's estimate writer the recorder, and the
    # acquisition waits for its raw-sample (compensation, identification), navigation
    # (identification, localisation) and truth (recorder) readers.
    comp.wait_log(r"event=endpoint_matched topic=magtensor/tensor side=writer readers=2 ", 30)
    loc.wait_log(r"event=endpoint_matched topic=magtensor/target_estimate side=writer readers=1 ", 30)
    acq = s.start("acquisition", "magtensor-acquisition", "acquisition.xml", "--pace", "fast",
                  "--wait-readers", "raw_sample=2,navigation=2,truth=1")
    ok(acq, acq.wait_exit(120))
    loc.wait_log(r"event=target_estimate .* last_sequence=6[4-9]\d", 60)
    n_est = sum(1 for l in loc.lines if "event=target_estimate " in l)

    def lines(role):
        try:
            with open(os.path.join(rec_dir, role + ".jsonl")) as f:
                return sum(1 for _ in f) - 1
        except OSError:
            return 0
    deadline = time.monotonic() + 60
    while not (lines("tensor") >= 650 and lines("truth") >= 650 and lines("target_estimate") >= n_est):
        check(time.monotonic() < deadline, "recording incomplete after 60 s")
        time.sleep(0.1)
    ok(rec, rec.stop())
    for p in (loc, comp, ident):
        ok(p, p.stop())
    out = os.path.join(s.o.work, "report")
    p, rc = s.run("report", ["magtensor-report", rec_dir, "--out", out], 120)
    check(rc == 0, f"magtensor-report exited {rc}; log {p.log_path}")
    figs = json.loads(p.stdout.strip().splitlines()[-1])["figures"]
    want = [f"component_{c}.png" for c in ("Gxx", "Gxy", "Gxz", "Gyy", "Gyz")] + ["norm.png", "methods.png", "track.png"]
    check(figs == want, f"figures {figs}, expected {want}")
    with open(os.path.join(out, "index.html")) as f:
        page = f.read()
    for fig in want:
        w, h = png_size(os.path.join(out, fig))
        size = os.path.getsize(os.path.join(out, fig))
        check(w >= 600 and h >= 300 and 10_000 <= size <= 2_000_000, f"{fig}: {w}x{h}, {size} bytes")
        check(f'<img src="{fig}"' in page, f"index.html does not link {fig}")
    plotted = json.load(open(os.path.join(out, "plotted.json")))
    tensors = [t["sample"] for t in read_jsonl(os.path.join(rec_dir, "tensor.jsonl"))[1]]
    truth = {t["sample"]["sequence_number"]: t["sample"] for t in read_jsonl(os.path.join(rec_dir, "truth.jsonl"))[1]}
    ests = [e["sample"] for e in read_jsonl(os.path.join(rec_dir, "target_estimate.jsonl"))[1]]
    check(len(ests) == n_est, f"recorded {len(ests)} estimates, the localiser logged {n_est}")
    for name, k in (("Gxx", 0), ("Gxy", 1), ("Gxz", 2), ("Gyy", 4), ("Gyz", 5)):
        d = plotted[f"component_{name}.png"]
        check(d["sequence"] == [t["sequence_number"] for t in tensors], f"{name}: plotted sequences differ")
        check(d["before"] == [t["raw_gradient"]["m"][k] for t in tensors], f"{name}: plotted G' differs")
        check(d["after"] == [t["compensated_gradient"]["m"][k] if t["compensated_valid"] else None for t in tensors],
              f"{name}: plotted G-hat differs")
        check(d["truth"] == [truth[t["sequence_number"]]["gradient_ideal"]["m"][k] for t in tensors],
              f"{name}: plotted truth differs")
    norm = plotted["norm.png"]
    check(all(abs(b - t["raw_invariants"]["contraction"]) <= 1e-9 * max(1, b) for b, t in zip(norm["before"], tensors)),
          "plotted norm differs from the tensors' contraction invariant")
    m = plotted["methods.png"]
    versions = {t["calibration_version"] for t in tensors if t["compensated_valid"]}
    check(len(versions) == 1 and m["labels"] == [f"v{versions.pop()} sensor-level"], f"methods: {m['labels']}")
    valid = [t for t in tensors if t["compensated_valid"]]
    check(m["samples"] == [len(valid)], f"methods: {m['samples']} tensors, {len(valid)} compensated")
    check(m["after"][0] < 0.1 * m["before"][0], f"compensation did not reduce the error: {m}")
    tr = plotted["track.png"]
    check(tr["north"] == [e["position"]["x"] for e in ests] and tr["east"] == [e["position"]["y"] for e in ests],
          "plotted estimates differ from the recorded ones")
    with_cov = sum(1 for e in ests if e["position_covariance"]["m"][0] > 0 and e["position_covariance"]["m"][4] > 0)
    check(tr["ellipses"] == with_cov and with_cov > 0, f"{tr['ellipses']} ellipses drawn, {with_cov} estimates have a covariance")
    # Malformed recordings: refused, naming file and line.
    bad = os.path.join(s.o.work, "bad")
    os.makedirs(bad, exist_ok=True)
    with open(os.path.join(rec_dir, "tensor.jsonl")) as f:
        text = f.read().splitlines()
    with open(os.path.join(bad, "tensor.jsonl"), "w") as f:
        f.write("\n".join(text[:5] + ["{not json"] + text[5:]) + "\n")
    for name, args, pattern in (("report-bad", ["magtensor-report", bad], r"tensor\.jsonl:6: malformed sample line"),
                                ("report-missing", ["magtensor-report", os.path.join(s.o.work, "nowhere")],
                                 r"nowhere' is not a directory")):
        p, rc = s.run(name, args, 60)
        check(rc == 2, f"{name}: exit {rc}, expected 2")
        p.wait_log(pattern, 5)
    print(f"report: {len(want)} PNGs (sizes checked), index.html links them, plotted values equal the recording "
          f"(650 tensors, {len(ests)} estimates); RMS error {m['before'][0]:.3f} -> {m['after'][0]:.4f} nT/m")


def case_wait_readers(s):
    """--wait-readers per topic: a VOLATILE reader of truth alone and one of navigation alone
    (nothing reads raw samples) each get every sample from sequence 0 of a fast run, because the
    acquisition waits for them (raw_sample=0,truth=1,navigation=1) before the first sample."""
    recs = {}
    for role in ("truth", "navigation"):
        r = s.start(f"record-{role}", "magtensor-record", "record.xml", "--out", os.path.join(s.o.work, role),
                    "--topics", role, "--until", f"{role}=650", "--timeout-ms", "120000")
        r.wait_log(r"event=record_started", 30)
        recs[role] = r
    acq = s.start("acquisition", "magtensor-acquisition", "acquisition.xml", "--pace", "fast",
                  "--wait-readers", "raw_sample=0,truth=1,navigation=1")
    m, _ = acq.wait_log(r"event=readers_(matched|missing).*", 30)
    check(m.group(1) == "matched" and "navigation=1" in m.group(0) and "truth=1" in m.group(0),
          f"acquisition did not report its truth and navigation readers matched: {m.group(0)}")
    ok(acq, acq.wait_exit(120))
    for role, r in recs.items():
        ok(r, r.wait_exit(60))
        seqs = [x["sample"]["sequence_number"] for x in read_jsonl(os.path.join(s.o.work, role, role + ".jsonl"))[1]]
        check(seqs == list(range(650)), f"{role}-only reader got {len(seqs)} samples, first {seqs[:3]}, "
              f"missing {sorted(set(range(650)) - set(seqs))[:10]}")
    print("wait_readers: a truth-only and a navigation-only reader each got sequences 0..649 of a fast run")


CASES = {"wait_readers": case_wait_readers, "report": case_report, "errors": case_errors, "echo": case_echo, "record_replay": case_record_replay}


if __name__ == "__main__":
    sys.exit(mp_harness.run_cases(CASES, Session))
