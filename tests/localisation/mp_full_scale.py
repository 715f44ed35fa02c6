#!/usr/bin/env python3
"""Multi-process test of the localiser's output full scale (issue 10), run by ctest.

The real processes in their own DDS domain on loopback, fed as in mp_localisation.py (the
reference scenario recorded to CSV, the manoeuvre through a FIFO, the pass only once compensator
and localiser applied the identifier's calibration, paced by the localiser's progress), with one
change: the localiser's config has <full_scale range_m="60"/>. The pass comes in from 150 m,
passes the target at ~36 m and leaves again, so the estimates and open list entries made beyond
60 m are out of full scale and those within it are valid.

Checks (log lines of the localiser, at debug level, and what a late-joining magtensor-record
receives over DDS):
  - every refused estimate / list entry is beyond 60 m (field "range" / "closest_range"), every
    published estimate within it, and there are refused and valid ones on both topics;
  - one warning `output_out_of_range` per episode (run of refusals on a topic) naming the topic
    and the field, and one `output_in_range` when a valid output ends an episode;
  - the late joiner receives exactly the estimates the localiser published (same sequences and
    positions), none beyond full scale; the target list holds the one target, CLOSED, confident,
    within 0.5 % of range of the scenario's dipole;
  - the localiser's ComponentStatus counts the refusals (reject_reasons
    target_estimate_out_of_range and target_out_of_range) exactly.

usage: mp_full_scale.py --bin DIR --source DIR --domain N --work DIR
"""
import json
import os
import re
import shutil
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "multiprocess"))
sys.path.insert(0, os.path.join(HERE, "..", "..", "components", "tools"))
sys.path.insert(0, HERE)
from magtensor_launch import check  # noqa: E402
import mp_harness  # noqa: E402
from mp_localisation import record_rows, run_on_fifo, scenario_dipole, starter  # noqa: E402

RANGE_FULL_SCALE_M = 60.0


def localiser_config(opts):
    """deploy/config/localisation.xml with the range full scale at 60 m (absolute paths)."""
    src = os.path.join(opts.source, "deploy", "config", "localisation.xml")
    with open(src) as f:
        text = f.read()
    text = text.replace('qos_file="../qos/magtensor.xml"', f'qos_file="{opts.source}/deploy/qos/magtensor.xml"')
    text = text.replace('scenario="../scenarios/paper.xml"', f'scenario="{opts.source}/deploy/scenarios/paper.xml"')
    text, n = re.subn(r'range_m="1000"', f'range_m="{RANGE_FULL_SCALE_M:g}"', text)
    check(n == 1, f"{src}: no <full_scale range_m=\"1000\"> to change")
    path = os.path.join(opts.work, "localisation-full-scale.xml")
    with open(path, "w") as f:
        f.write(text)
    return path


def read_jsonl(path):
    try:
        with open(path) as f:
            return [json.loads(l)["sample"] for l in f.read().splitlines()[1:] if l.strip()]
    except (OSError, ValueError):
        return []  # not written (flushed) yet


def parse_log(lines, est_topic, target_topic):
    """The localiser's published estimates, refusals, warnings and episode ends, in log order."""
    rx_pub = re.compile(r"event=target_estimate target_id=\d+ kind=\S+ x_m=(\S+) y_m=(\S+) z_m=(\S+) .*range_m=(\S+) "
                        r".*last_sequence=(\d+)")
    rx_ref = re.compile(r"event=output_refused topic=(\S+) field=(\S+) value=(\S+) target_id=\d+ last_sequence=(\d+)")
    rx_warn = re.compile(r"event=output_out_of_range topic=(\S+) field=(\S+) value=(\S+) min=\S+ max=(\S+)")
    rx_end = re.compile(r"event=output_in_range topic=(\S+) refused=(\d+)")
    out = {"published": [], "refused": {est_topic: [], target_topic: []}, "events": [], "warnings": [], "ends": []}
    for line in list(lines):
        if m := rx_pub.search(line):
            out["published"].append(m)
            out["events"].append((est_topic, False))
        elif m := rx_ref.search(line):
            out["refused"][m.group(1)].append(m)
            out["events"].append((m.group(1), True))
        elif m := rx_warn.search(line):
            out["warnings"].append(m)
        elif m := rx_end.search(line):
            out["ends"].append((m.group(1), int(m.group(2))))
    return out


def episodes(events, topic):
    """Runs of refusals on `topic` in log order: events are (topic, refused?) pairs."""
    runs, current = [], 0
    for t, refused in events:
        if t != topic:
            continue
        if refused:
            current += 1
        elif current:
            runs.append(current)
            current = 0
    return runs, current  # closed runs, and the run still open at the end


def run(opts, procs):
    scenario = os.path.join(opts.source, "deploy", "scenarios", "paper.xml")
    start = starter(opts, procs, {"localisation.xml": localiser_config(opts)})

    rows, first_pass = record_rows(start, "record-csv", os.path.join(opts.work, "paper.csv"), 120)
    loc, comp, ident, _ = run_on_fifo(opts, start, rows, first_pass, 120)
    # The 60 m full scale is below the 150 m range gates: the localiser says so at start.
    loc.wait_log(r"event=full_scale_below_range_gate range_m=60 max_range_m=150 ", 5)
    # Processed up to the last multiple of 20 (progress is logged every 20th sample; the pass
    # ends at 649, within the 1 s publish period of the last estimate: the poll below settles it).
    last = int(rows[-1].split(",")[1]) // 20 * 20
    i = 0
    while True:
        m, i = loc.wait_log(r"event=processed sequence=(\d+)", 60, i)
        i += 1
        if int(m.group(1)) >= last:
            break

    est_topic, target_topic = "magtensor/target_estimate", "magtensor/target"

    # A late joiner gets what was published (TRANSIENT_LOCAL: 16 estimates, the list, the status).
    rec_dir = os.path.join(opts.work, "late")
    shutil.rmtree(rec_dir, ignore_errors=True)  # never read an earlier run's files
    late = start("late-record", "magtensor-record", "record.xml", "--out", rec_dir,
                 "--topics", "target_estimate,target,status", "--duration-ms", "60000")
    deadline = time.monotonic() + 30
    while True:
        # The localiser's log (it may still be working on the last samples: parsed again each time).
        log = parse_log(loc.lines, est_topic, target_topic)
        want = {"target_estimate_out_of_range": len(log["refused"][est_topic]),
                "target_out_of_range": len(log["refused"][target_topic])}
        estimates = read_jsonl(os.path.join(rec_dir, "target_estimate.jsonl"))
        targets = read_jsonl(os.path.join(rec_dir, "target.jsonl"))
        status = [s for s in read_jsonl(os.path.join(rec_dir, "status.jsonl")) if s["component_name"] == "localisation"]
        counted = {r["reason"]: r["count"] for r in status[-1]["reject_reasons"]} if status else {}
        if (len(estimates) == len(log["published"]) and targets
                and all(counted.get(k) == v for k, v in want.items())):
            break
        check(time.monotonic() < deadline,
              f"late joiner after 30 s: {len(estimates)}/{len(log['published'])} estimates, {len(targets)} targets, "
              f"localisation status counts {counted} (want {want}); log: {late.log_path}")
        check(late.p.poll() is None, f"late recorder exited ({late.p.returncode}); log: {late.log_path}")
        time.sleep(0.2)  # polls the recorder's files (flushed every 500 ms); the deadline bounds it
    published, refused, warnings, ends = log["published"], log["refused"], log["warnings"], log["ends"]

    check(len(published) >= 5, f"only {len(published)} estimates published; log: {loc.log_path}")
    check(len(refused[est_topic]) >= 2, f"only {len(refused[est_topic])} estimates refused; log: {loc.log_path}")
    check(len(refused[target_topic]) >= 1, f"no list entry refused; log: {loc.log_path}")
    check(len(published) <= 16, f"{len(published)} estimates: more than the late joiner's history of 16")
    for m in published:
        check(float(m.group(4)) <= RANGE_FULL_SCALE_M, f"estimate at {m.group(4)} m published: {m.group(0)}")
    for topic, field in ((est_topic, "range"), (target_topic, "closest_range")):
        for m in refused[topic]:
            check(m.group(2) == field and float(m.group(3)) > RANGE_FULL_SCALE_M, f"refused for another reason: {m.group(0)}")
    # Estimates: refused on the way in and on the way out, valid ones between. One warning per
    # episode; each episode a valid estimate ended is logged with its count.
    runs, open_run = episodes(log["events"], est_topic)
    est_warnings = [w for w in warnings if w.group(1) == est_topic]
    check(len(runs) >= 1 and open_run >= 1, f"estimate refusals not on both sides: runs {runs}, open {open_run}")
    check([n for t, n in ends if t == est_topic] == runs, f"episode ends logged {ends}, runs {runs}")
    check(len(est_warnings) == len(runs) + 1, f"{len(est_warnings)} warnings for {len(runs) + 1} episodes")
    # Target list: valid open entries are not logged one by one, so only the pairing is checked.
    target_warnings = [w for w in warnings if w.group(1) == target_topic]
    target_ends = [n for t, n in ends if t == target_topic]
    check(target_warnings and len(target_warnings) - len(target_ends) in (0, 1) and
          sum(target_ends) <= len(refused[target_topic]),
          f"target topic: {len(target_warnings)} warnings, episode ends {target_ends}")
    for w in warnings:
        check(w.group(2) in ("range", "closest_range") and float(w.group(4)) == RANGE_FULL_SCALE_M,
              f"warning does not name the field and the full scale: {w.group(0)}")
    # The pass ends inside the anomaly: the localiser closes its target when it stops (and waits
    # for the readers' acknowledgements), so the recorder, still running, receives the close.
    check(loc.stop() == 0, f"localisation did not shut down cleanly; log: {loc.log_path}")
    deadline = time.monotonic() + 15
    while not any(t["state"] == "TARGET_CLOSED" for t in read_jsonl(os.path.join(rec_dir, "target.jsonl"))):
        check(time.monotonic() < deadline, f"no TARGET_CLOSED received within 15 s of the localiser's stop; "
                                           f"log: {late.log_path}")
        time.sleep(0.2)  # polls the recorder's file; the deadline bounds it
    for p in (late, comp, ident):
        check(p.stop() == 0, f"{p.name} did not shut down cleanly; log: {p.log_path}")
    # The estimate episode still open at the end is summed up when the localiser stops.
    _, still_open = episodes(parse_log(loc.lines, est_topic, target_topic)["events"], est_topic)
    m, _ = loc.wait_log(rf"event=output_still_out_of_range topic={re.escape(est_topic)} refused=(\d+)", 5)
    check(int(m.group(1)) == still_open, f"open estimate episode summed up as {m.group(1)}, the log has {still_open}")

    # Received = published: same sequences and positions (the log has 12 significant digits).
    got = [(e["last_sequence"], [e["position"][k] for k in "xyz"]) for e in estimates]
    sent = [(int(m.group(5)), [float(m.group(k)) for k in (1, 2, 3)]) for m in published]
    check([g[0] for g in got] == [q[0] for q in sent], f"received estimates {[g[0] for g in got]} != published "
                                                       f"{[q[0] for q in sent]}")
    for (seq, a), (_, b) in zip(got, sent):
        check(all(abs(x - y) <= 1e-6 * max(1.0, abs(y)) for x, y in zip(a, b)), f"estimate {seq}: received {a}, logged {b}")
    refused_seqs = {int(m.group(4)) for m in refused[est_topic]}
    check(not refused_seqs & {g[0] for g in got}, f"refused estimates received: {refused_seqs & {g[0] for g in got}}")
    listed = {}
    for t in read_jsonl(os.path.join(rec_dir, "target.jsonl")):
        listed[t["target_id"]] = t
    check(len(listed) == 1, f"target list {sorted(listed)}: one pass, one target")
    t = next(iter(listed.values()))
    pos, _ = scenario_dipole(scenario)
    err = 100 * sum((a - b) ** 2 for a, b in zip((t["position"][k] for k in "xyz"), pos)) ** 0.5 / t["closest_range"]
    check(t["state"] == "TARGET_CLOSED" and t["confident"] and t["closest_range"] <= RANGE_FULL_SCALE_M and err <= 0.5,
          f"target entry {t['state']} confident={t['confident']} closest_range {t['closest_range']} m, "
          f"{err:.3f} % of range ({t['quality_detail']})")
    print(f"range full scale {RANGE_FULL_SCALE_M:g} m over DDS: {len(published)} estimates published and received, "
          f"{len(refused[est_topic])} refused ({len([w for w in warnings if w.group(1) == est_topic])} episodes, one "
          f"warning each); target list: {len(refused[target_topic])} open entries refused, target closed at "
          f"{t['closest_range']:.1f} m, {err:.4f} % of range from the dipole; status counts {want}")


if __name__ == "__main__":
    sys.exit(mp_harness.run_cases(lambda s: run(s.opts, s.procs)))
