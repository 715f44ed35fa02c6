#!/usr/bin/env python3
"""Every XML file in the repository is well-formed XML for a strict, standard parser.

Fast DDS's and tinyxml2's parsers are lenient (a `--` inside a comment loads fine), so this
checks each file with expat (python3's xml.etree) and, as a second opinion, with libxml2's
xmllint. Fails naming file, line and column of the first error of every bad file.

usage: check_xml.py SOURCE_DIR [XMLLINT]
"""
import os
import subprocess
import sys
import xml.etree.ElementTree as ET

SKIP_DIRS = {".git", "__pycache__"}


def xml_files(root):
    for d, dirs, files in os.walk(root):
        # build trees (build/, build-*/) hold generated files, not the repository's.
        dirs[:] = sorted(x for x in dirs if x not in SKIP_DIRS and not x.startswith("build")
                         and not os.path.exists(os.path.join(d, x, "CMakeCache.txt")))
        for f in sorted(files):
            if f.endswith(".xml"):
                yield os.path.join(d, f)


def main():
    root = sys.argv[1]
    xmllint = sys.argv[2] if len(sys.argv) > 2 else None
    files = list(xml_files(root))
    rel = [os.path.relpath(f, root) for f in files]
    # The walk must find the files that matter, or this test would pass on nothing.
    for must in ("deploy/qos/magtensor.xml", "deploy/config/recorder.xml", "deploy/scenarios/paper.xml"):
        if must not in rel:
            print(f"FAILED: {must} not found under {root}")
            return 1
    bad = []
    for f, r in zip(files, rel):
        try:
            ET.parse(f)
        except ET.ParseError as e:
            line, col = e.position
            bad.append(f"{r}:{line}:{col}: expat: {e}")
        if xmllint:
            p = subprocess.run([xmllint, "--noout", f], capture_output=True, text=True)
            if p.returncode != 0:
                bad.append(f"{r}: xmllint: {p.stderr.strip().splitlines()[0]}")
    for b in bad:
        print("FAILED:", b)
    print(f"{len(files)} XML files checked ({'expat + xmllint' if xmllint else 'expat'}), {len(bad)} errors")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
