#!/usr/bin/env python3
"""magtensor-localisation refuses a bad <full_scale> (issue 10) before it creates any DDS entity:
exit code 2 and a config_error naming file, line, element and attribute (as the other
components' config readers do, dds::XmlConfig). Run by ctest; no DDS traffic, no domain.

Each case is deploy/config/localisation.xml with its <full_scale> element replaced.

usage: config_errors.py --bin DIR --source DIR --work DIR
"""
import argparse
import os
import re
import subprocess
import sys

CASES = [
    # (attributes of <full_scale>, expected problem (regex))
    ('range_m="0"', r"attribute 'range_m' must be a positive number, not '0'"),
    ('moment_Am2="-1e6"', r"attribute 'moment_Am2' must be a positive number, not '-1e6'"),
    ('field_nT="inf"', r"attribute 'field_nT': 'inf' is not a finite number"),
    ('position_m="ten km"', r"attribute 'position_m': 'ten km' is not a finite number"),
    ('position_sigma_m="nan"', r"attribute 'position_sigma_m': 'nan' is not a finite number"),
    ('moment_sigma_Am2="1e200"', r"attribute 'moment_sigma_Am2' must be a positive number at most 1e\+150, "
                                 r"not '1e200'"),
    # A typo must not fall back to the default silently.
    ('rang_m="100"', r"unknown attribute 'rang_m'"),
]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", required=True)
    ap.add_argument("--source", required=True)
    ap.add_argument("--work", required=True)
    opts = ap.parse_args()
    os.makedirs(opts.work, exist_ok=True)
    cfg = os.path.join(opts.source, "deploy", "config")
    with open(os.path.join(cfg, "localisation.xml")) as f:
        text = f.read()
    text = text.replace('qos_file="../qos/magtensor.xml"', f'qos_file="{opts.source}/deploy/qos/magtensor.xml"')
    text = text.replace('scenario="../scenarios/paper.xml"', f'scenario="{opts.source}/deploy/scenarios/paper.xml"')
    element = re.compile(r"<full_scale\b[^>]*/>", re.S)
    if len(element.findall(text)) != 1:
        print("FAIL: deploy/config/localisation.xml no longer has one <full_scale .../> element")
        return 1
    failures = 0
    for k, (attrs, problem) in enumerate(CASES):
        bad = element.sub(f"<full_scale {attrs}/>", text)
        line = bad[:bad.index("<full_scale")].count("\n") + 1
        path = os.path.join(opts.work, f"localisation-full-scale-{k}.xml")
        with open(path, "w") as f:
            f.write(bad)
        p = subprocess.run([os.path.join(opts.bin, "magtensor-localisation"), "--config", path],
                           capture_output=True, text=True, timeout=60)
        out = p.stdout + p.stderr
        want = re.escape(path) + f":{line}: /magtensor_component/localisation/full_scale: " + problem
        if p.returncode != 2 or not re.search(r"event=config_error .*" + want, out):
            print(f"FAIL: <full_scale {attrs}/>: exit {p.returncode}, expected 2 and /{want}/; output:\n{out}")
            failures += 1
        else:
            print(f"ok: <full_scale {attrs}/> refused: line {line}, {problem}")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
