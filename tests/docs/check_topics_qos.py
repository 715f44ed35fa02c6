#!/usr/bin/env python3
"""idl/TOPICS.md stays true to deploy/qos/magtensor.xml and the topic defaults.

Checks, with a strict XML parser:
  - the QoS table of TOPICS.md ("| `profile` | writer | ... |" rows) has one row per
    data_writer and data_reader profile of the QoS file, and every cell (reliability,
    durability, history, deadline, liveliness, heartbeat) equals what the file says;
  - every participant profile TOPICS.md names exists in the file;
  - the topic table's default names and profiles equal the components' defaults
    (components/dds/src/config.cpp) and every profile it names exists.
--print writes the table rows the QoS file implies (to paste into TOPICS.md).

usage: check_topics_qos.py SOURCE_DIR [--print]
"""
import os
import re
import sys
import xml.etree.ElementTree as ET

NS = "{http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles}"


def find(e, path):
    return e.find("/".join(NS + p for p in path.split("/")))


def duration(e):
    if e is None:
        return None
    sec = find(e, "sec")
    nsec = find(e, "nanosec")
    return (int(sec.text) if sec is not None else 0) + (int(nsec.text) if nsec is not None else 0) / 1e9


def seconds(v):
    return f"{v:g} s"


def profile_cells(p, side):
    rel = find(p, "qos/reliability/kind")
    dur = find(p, "qos/durability/kind")
    hk = find(p, "topic/historyQos/kind")
    hd = find(p, "topic/historyQos/depth")
    history = "—" if hk is None else (f"{hk.text} {hd.text}" if hk.text == "KEEP_LAST" else hk.text)
    dl = duration(find(p, "qos/deadline/period"))
    lv = find(p, "qos/liveliness")
    if lv is None:
        live = "—"
    else:
        kind = find(lv, "kind")
        lease = duration(find(lv, "lease_duration"))
        ann = duration(find(lv, "announcement_period"))
        live = (kind.text if kind is not None else "AUTOMATIC") + \
            (f", lease {seconds(lease)}" if lease is not None else "") + \
            (f", announced every {seconds(ann)}" if ann is not None and side == "writer" else "")
    hb = duration(find(p, "times/heartbeatPeriod"))
    heartbeat = "n/a" if side == "reader" else ("—" if hb is None else seconds(hb))
    resp = duration(find(p, "times/nackResponseDelay" if side == "writer" else "times/heartbeatResponseDelay"))
    return [rel.text if rel is not None else "—", dur.text if dur is not None else "—", history,
            "—" if dl is None else seconds(dl), live, heartbeat, "—" if resp is None else seconds(resp)]


def expected_rows(qos_file):
    root = ET.parse(qos_file).getroot()
    profiles = find(root, "profiles")
    rows = {}
    for tag, side in (("data_writer", "writer"), ("data_reader", "reader")):
        for p in profiles.findall(NS + tag):
            rows[(p.get("profile_name"), side)] = profile_cells(p, side)
    participants = {p.get("profile_name") for p in profiles.findall(NS + "participant")}
    return rows, participants


def doc_rows(text):
    rows = {}
    for line in text.splitlines():
        m = re.match(r"\|\s*`([a-z0-9_]+)`\s*\|\s*(writer|reader)\s*\|(.*)\|\s*$", line)
        if m:
            rows[(m.group(1), m.group(2))] = [c.strip() for c in m.group(3).split("|")]
    return rows


def main():
    src = sys.argv[1]
    qos_file = os.path.join(src, "deploy", "qos", "magtensor.xml")
    rows, participants = expected_rows(qos_file)
    order = sorted(rows, key=lambda k: (list(rows).index((k[0], "writer")) if (k[0], "writer") in rows else 99, k[1] == "reader"))
    if "--print" in sys.argv:
        for k in order:
            print(f"| `{k[0]}` | {k[1]} | " + " | ".join(rows[k]) + " |")
        return 0
    with open(os.path.join(src, "idl", "TOPICS.md")) as f:
        text = f.read()
    doc = doc_rows(text)
    bad = []
    if len(rows) < 10:
        bad.append(f"only {len(rows)} endpoint profiles found in {qos_file}")
    for k in order:
        if k not in doc:
            bad.append(f"TOPICS.md has no row for profile `{k[0]}` ({k[1]}); expected: "
                       f"| `{k[0]}` | {k[1]} | " + " | ".join(rows[k]) + " |")
        elif doc[k] != rows[k]:
            bad.append(f"TOPICS.md row `{k[0]}` {k[1]}: {doc[k]} but the QoS file says {rows[k]}")
    for k in doc:
        if k not in rows:
            bad.append(f"TOPICS.md lists profile `{k[0]}` ({k[1]}) that the QoS file does not have")
    for name in set(re.findall(r"`(magtensor_participant[a-z_]*)`", text)):
        if name not in participants:
            bad.append(f"TOPICS.md names participant profile `{name}`, not in the QoS file ({sorted(participants)})")
    # Topic table vs the components' defaults.
    with open(os.path.join(src, "components", "dds", "src", "config.cpp")) as f:
        defaults = dict((role, (name, prof)) for role, name, prof in
                        re.findall(r'\{"([a-z_]+)", \{"([^"]+)", "([^"]+)"\}\}', f.read()))
    if len(defaults) < 8:
        bad.append(f"found only {len(defaults)} topic defaults in config.cpp")
    topics = dict(re.findall(r"^\| `(magtensor/[a-z_]+)` \| `[A-Za-z]+` \([a-z]+\.idl\) \| `[a-z_]+`(?:, `[a-z_]+`)* \| `([a-z0-9_]+)` \|",
                             text, re.M))
    for role, (name, prof) in defaults.items():
        if topics.get(name) != prof:
            bad.append(f"topic table: `{name}` (role {role}) should have profile `{prof}`, has {topics.get(name)}")
        if (prof, "writer") not in rows or (prof, "reader") not in rows:
            bad.append(f"default profile `{prof}` of role {role} lacks a writer or reader profile in the QoS file")
    for b in bad:
        print("FAILED:", b)
    print(f"{len(rows)} endpoint profiles, {len(topics)} topics, {len(participants)} participant profiles checked; "
          f"{len(bad)} problems")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
