#!/usr/bin/env python3
"""Runs magtensor-eval as the core issue states and checks its JSON and its errors."""
import json
import subprocess
import sys

EVAL, SCENARIO = sys.argv[1], sys.argv[2]
REQUIRED = ["name", "rank", "rms_before_nT_per_m", "rms_after_nT_per_m", "residual_percent",
            "compensated_eq32_percent", "identify_ms"]
failures = []


def check(cond, what):
    if not cond:
        failures.append(what)


out = subprocess.run([EVAL, "--scenario", SCENARIO, "--method", "none", "--method", "truth",
                      "--json"], capture_output=True, text=True, timeout=240)
check(out.returncode == 0, f"exit code {out.returncode}: {out.stderr}")
doc = json.loads(out.stdout)
methods = {m["name"]: m for m in doc["methods"]}
check(list(methods) == ["none", "truth"], f"methods {list(methods)}")
for name, m in methods.items():
    for field in REQUIRED:
        check(field in m, f"{name}: missing {field}")
    check(abs(m["residual_percent"] - 100.0 * m["rms_after_nT_per_m"] / m["rms_before_nT_per_m"])
          < 1e-6 * max(1.0, m["residual_percent"]), f"{name}: residual_percent inconsistent")
none, truth = methods["none"], methods["truth"]
check(abs(none["residual_percent"] - 100.0) < 1e-9, f"none leaves {none['residual_percent']} %")
check(none["rms_before_nT_per_m"] > 100.0, "uncompensated error implausibly small")
# Core issue: truth leaves under 1 % of the error (the §4 linearisation).
check(0.0 < truth["residual_percent"] < 1.0, f"truth leaves {truth['residual_percent']} %")
check(truth["compensated_eq32_percent"] > 95.0, f"truth eq32 {truth['compensated_eq32_percent']}")
# Issue 5: the localisation object, after the default compensation and without it.
loc = doc.get("localisation", {})
for part in ["closed_form", "refined", "uncompensated_closed_form", "uncompensated_refined"]:
    check(part in loc, f"localisation: missing {part}")
    for field in ["samples", "position_error_median_percent", "position_error_p90_percent",
                  "moment_error_median_percent"]:
        check(field in loc.get(part, {}), f"localisation.{part}: missing {field}")
if not failures:
    check(loc["closed_form"]["samples"] > 50, "closed form: too few estimates")
    check(loc["closed_form"]["position_error_median_percent"] <= 2.0, f"closed form {loc['closed_form']}")
    check(loc["refined"]["position_error_median_percent"] <= 0.5, f"refined {loc['refined']}")
    check(loc["refined"]["moment_error_median_percent"] <= 2.0, f"refined moment {loc['refined']}")
    print("localisation after {}: closed form median {:.3f} %, refined median {:.3f} %, moment {:.3f} %"
          .format(loc["compensation"], loc["closed_form"]["position_error_median_percent"],
                  loc["refined"]["position_error_median_percent"],
                  loc["refined"]["moment_error_median_percent"]))

print(f"none: before {none['rms_before_nT_per_m']:.3f} nT/m; truth: after "
      f"{truth['rms_after_nT_per_m']:.4f} nT/m = {truth['residual_percent']:.4f} %, "
      f"eq32 {truth['compensated_eq32_percent']:.3f} %")

# The table form carries the same figures.
table = subprocess.run([EVAL, "--scenario", SCENARIO, "--method", "truth", "--no-localisation"],
                       capture_output=True,
                       text=True, timeout=240)
check(table.returncode == 0 and "truth" in table.stdout and
      f"{truth['residual_percent']:.4f}" in table.stdout, f"table: {table.stdout}")

# Errors name what is wrong.
bad = subprocess.run([EVAL, "--scenario", SCENARIO, "--method", "nosuch"],
                     capture_output=True,
                     text=True, timeout=60)
check(bad.returncode == 2 and "unknown method 'nosuch'" in bad.stderr, f"bad method: {bad.stderr}")
missing = subprocess.run([EVAL, "--scenario", "/nonexistent/scenario.xml", "--no-localisation"],
                         capture_output=True,
                         text=True, timeout=60)
check(missing.returncode == 1 and "/nonexistent/scenario.xml" in missing.stderr,
      f"missing file: {missing.stderr}")

if failures:
    print("FAILED:\n  " + "\n  ".join(failures))
    sys.exit(1)
print("eval checks passed")
