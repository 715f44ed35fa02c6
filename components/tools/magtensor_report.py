#!/usr/bin/env python3
"""magtensor-report RECORDING [--out DIR]: PNG figures and a one-page HTML index of a
magtensor-record recording (components/tools/RECORDING.md). python3 + matplotlib (Debian's
python3-matplotlib) only.

Figures (as far as the recording holds the topics they need):
  component_<G>.png   the five independent tensor components Gxx Gxy Gxz Gyy Gyz before
                      (G') and after (G-hat) compensation against the truth G_ideal (the paper's
                      Figs 2-6; needs tensor, truth for the truth curve)
  norm.png            Frobenius norm ||G||_F before/after against the truth (Fig 7)
  methods.png         RMS error before and after compensation per calibration used (Fig 8;
                      needs tensor + truth; one bar pair per calibration version/method)
  track.png           localisation: vehicle track, estimated target positions with 2-sigma
                      covariance ellipses, true target position; and position error vs time
                      (needs target_estimate; truth for the errors)
Also writes plotted.json: the values each figure plots, so a test can compare them with the
recording. Exit codes: 0, 2 unreadable/malformed recording or nothing to plot.
"""
import argparse
import html
import json
import math
import os
import sys

COMPONENTS = [("Gxx", 0), ("Gxy", 1), ("Gxz", 2), ("Gyy", 4), ("Gyz", 5)]  # row-major index


class ReportError(Exception):
    pass


def read_topic(rec, role, required=False):
    path = os.path.join(rec, role + ".jsonl")
    if not os.path.exists(path):
        if required:
            raise ReportError(f"{path}: missing (record it with magtensor-record --topics {role},...)")
        return None
    try:
        with open(path) as f:
            lines = f.read().splitlines()
    except OSError as e:
        raise ReportError(f"{path}: cannot read: {e}")
    if not lines:
        raise ReportError(f"{path}:1: empty file, expected a header line")
    try:
        header = json.loads(lines[0])
    except ValueError as e:
        raise ReportError(f"{path}:1: header is not JSON: {e}")
    if not isinstance(header, dict) or header.get("magtensor_recording") != 1 or header.get("role") != role:
        raise ReportError(f"{path}:1: not a magtensor recording header for role '{role}'")
    out = []
    for n, line in enumerate(lines[1:], start=2):
        if not line:
            continue
        try:
            j = json.loads(line)
            out.append((j["t_ns"], j["sample"]))
        except (ValueError, KeyError, TypeError) as e:
            raise ReportError(f"{path}:{n}: malformed sample line: {e}")
    return out


def runs(samples):
    """Run index per sample: a new acquisition run restarts sequence numbers at 0."""
    run, last, out = -1, None, []
    for t, s in samples:
        seq = s["sequence_number"]
        if last is None or seq <= last:
            run += 1
        last = seq
        out.append((run, seq, s))
    return out


def run_spans(samples):
    """[(first t_ns, last t_ns)] of each run of a stream."""
    spans = []
    for (t, _), (r, _, _) in zip(samples, runs(samples)):
        if r == len(spans):
            spans.append([t, t])
        spans[r][1] = t
    return spans


def match_runs(tensors, truth):
    """Tensor run -> the truth run received at the same time. A recording can hold runs without
    truth (calibration runs with --truth false) and runs of one scenario share sequence numbers
    and timestamps, so a tensor run is paired only with a truth run whose reception overlaps at
    least half of its own."""
    out = {}
    truth_spans = run_spans(truth)
    for i, (a0, a1) in enumerate(run_spans(tensors)):
        need = 0.5 * (a1 - a0 + 1_000_000)  # + 1 ms: a run of one sample
        for j, (b0, b1) in enumerate(truth_spans):
            if min(a1, b1) - max(a0, b0) + 1_000_000 >= need:
                out[i] = j
                break
    return out


def rms(values):
    return math.sqrt(sum(v * v for v in values) / len(values)) if values else float("nan")


def frob(m):
    return math.sqrt(sum(x * x for x in m))


def main():
    ap = argparse.ArgumentParser(prog="magtensor-report", description=__doc__.split("\n\n")[0])
    ap.add_argument("recording", help="directory written by magtensor-record")
    ap.add_argument("--out", help="output directory (default RECORDING/report)")
    ap.add_argument("--run", type=int, default=None,
                    help="acquisition run to plot in the component figures (default: the last)")
    o = ap.parse_args()
    if not os.path.isdir(o.recording):
        raise ReportError(f"recording '{o.recording}' is not a directory")
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Ellipse

    out = o.out or os.path.join(o.recording, "report")
    os.makedirs(out, exist_ok=True)
    tensors = read_topic(o.recording, "tensor")
    truth = read_topic(o.recording, "truth")
    estimates = read_topic(o.recording, "target_estimate")
    calibrations = read_topic(o.recording, "calibration") or []
    if not tensors and not estimates:
        raise ReportError(f"{o.recording}: neither tensor.jsonl nor target_estimate.jsonl with samples: nothing to plot")
    figures, plotted, summary = [], {}, []
    truth_runs = {(r, q): s for r, q, s in runs(truth)} if truth else {}
    paired = match_runs(tensors, truth) if tensors and truth else {}
    # keyed by (tensor run, sequence)
    truth_by = {(r, q): truth_runs[(paired[r], q)] for r in paired for (rr, q) in truth_runs if rr == paired[r]}

    if tensors:
        tr = runs(tensors)
        run = o.run if o.run is not None else tr[-1][0]
        sel = [(q, s) for r, q, s in tr if r == run]
        if not sel:
            raise ReportError(f"--run {run}: the recording has runs 0..{tr[-1][0]}")
        seq = [q for q, _ in sel]
        for name, k in COMPONENTS + [("norm", None)]:
            before = [s["raw_gradient"]["m"][k] if k is not None else frob(s["raw_gradient"]["m"]) for _, s in sel]
            after = [(s["compensated_gradient"]["m"][k] if k is not None else frob(s["compensated_gradient"]["m"]))
                     if s["compensated_valid"] else None for _, s in sel]
            true = [(truth_by[(run, q)]["gradient_ideal"]["m"][k] if k is not None
                     else frob(truth_by[(run, q)]["gradient_ideal"]["m"])) if (run, q) in truth_by else None
                    for q in seq]
            fig, ax = plt.subplots(figsize=(8, 3.6), dpi=100)
            ax.plot(seq, before, color="tab:red", lw=0.9, label="before compensation (G')")
            ax.plot(seq, [math.nan if v is None else v for v in after], color="tab:blue", lw=0.9,
                    label="after compensation (Ĝ)")
            if any(v is not None for v in true):
                ax.plot(seq, [math.nan if v is None else v for v in true], color="black", lw=0.8, ls="--",
                        label="truth (G_ideal)")
            label = "‖G‖_F" if k is None else name
            ax.set_xlabel("sample (sequence number)")
            ax.set_ylabel(f"{label} (nT/m)")
            ax.set_title(f"{label}, run {run}: before and after compensation")
            ax.legend(fontsize=8, loc="best")
            ax.grid(alpha=0.3)
            fname = "norm.png" if k is None else f"component_{name}.png"
            fig.tight_layout()
            fig.savefig(os.path.join(out, fname))
            plt.close(fig)
            figures.append((fname, f"{label} before/after compensation vs truth (run {run})"))
            plotted[fname] = {"sequence": seq, "before": before, "after": after, "truth": true}
        # Method comparison: per calibration that compensated tensors, RMS of all five
        # components' error against the truth, before and after (all runs).
        groups = {}
        for r, q, s in tr:
            t = truth_by.get((r, q))
            if t is None or not s["compensated_valid"]:
                continue
            g = groups.setdefault((s["calibration_version"], s["calibration_method"]), ([], []))
            for _, k in COMPONENTS:
                g[0].append(s["raw_gradient"]["m"][k] - t["gradient_ideal"]["m"][k])
                g[1].append(s["compensated_gradient"]["m"][k] - t["gradient_ideal"]["m"][k])
        if groups:
            keys = sorted(groups)
            labels = [f"v{v} {m}" for v, m in keys]
            before = [rms(groups[k][0]) for k in keys]
            after = [rms(groups[k][1]) for k in keys]
            fig, ax = plt.subplots(figsize=(8, 3.8), dpi=100)
            x = range(len(keys))
            ax.bar([i - 0.2 for i in x], before, 0.4, color="tab:red", label="before")
            ax.bar([i + 0.2 for i in x], after, 0.4, color="tab:blue", label="after")
            ax.set_xticks(list(x))
            ax.set_xticklabels(labels, rotation=15, fontsize=8)
            ax.set_yscale("log")
            ax.set_ylabel("RMS error of Gxx Gxy Gxz Gyy Gyz (nT/m)")
            ax.set_title("Compensation by calibration used (every compensated tensor with truth)")
            ax.legend(fontsize=8)
            ax.grid(alpha=0.3, axis="y")
            fig.tight_layout()
            fig.savefig(os.path.join(out, "methods.png"))
            plt.close(fig)
            figures.append(("methods.png", "method comparison: RMS error before/after per calibration"))
            plotted["methods.png"] = {"labels": labels, "before": before, "after": after,
                                      "samples": [len(groups[k][0]) // 5 for k in keys]}
            for lab, b, a, k in zip(labels, before, after, keys):
                summary.append(f"{lab}: RMS error {b:.3f} → {a:.4f} nT/m over {len(groups[k][0]) // 5} tensors")

    if estimates:
        est = [s for _, s in estimates]
        ex = [e["position"]["x"] for e in est]
        ey = [e["position"]["y"] for e in est]
        q = [e["quality"] for e in est]
        target = None
        if truth and truth[0][1]["targets"]:
            target = truth[0][1]["targets"][0]["position"]
        fig, (ax, axz, ax2) = plt.subplots(1, 3, figsize=(14, 4.6), dpi=100)
        # Overview: the pass within 60 m of the target (the vehicle track may run for kilometres).
        cx, cy = (target["x"], target["y"]) if target else (sum(ex) / len(ex), sum(ey) / len(ey))
        if truth:
            near = [(s["centroid_world"]["x"], s["centroid_world"]["y"]) for _, s in truth
                    if math.hypot(s["centroid_world"]["x"] - cx, s["centroid_world"]["y"] - cy) < 60]
            ax.plot([p[1] for p in near], [p[0] for p in near], ".", color="0.6", ms=1.5, label="vehicle (array centroid)")
        if target:
            ax.plot(target["y"], target["x"], "k*", ms=12, label="true target")
        ax.scatter(ey, ex, c=q, cmap="viridis", vmin=0.5, vmax=1, s=14, zorder=3, label="estimates (colour: quality)")
        ax.set_xlim(cy - 60, cy + 60)
        ax.set_ylim(cx - 60, cx + 60)
        ax.set_aspect("equal", adjustable="box")
        ax.set_xlabel("east (m)")
        ax.set_ylabel("north (m)")
        ax.set_title("Pass within 60 m of the target")
        ax.legend(fontsize=7, loc="upper left")
        ax.grid(alpha=0.3)
        # Zoom: estimates relative to the true target (or their mean), 2-sigma ellipses.
        dn = [x - cx for x in ex]
        de = [y - cy for y in ey]
        axz.scatter(de, dn, c=q, cmap="viridis", vmin=0.5, vmax=1, s=14, zorder=3)
        ellipses = 0
        for e, n0, e0 in zip(est, dn, de):
            c = e["position_covariance"]["m"]
            cxx, cxy, cyy = c[0], c[1], c[4]
            if cxx <= 0 or cyy <= 0:
                continue  # closed-form estimates carry no covariance
            # eigen-decomposition of the north/east block, drawn with east horizontal
            half = math.sqrt(max((cxx - cyy) ** 2 / 4 + cxy * cxy, 0))
            l1, l2 = (cxx + cyy) / 2 + half, max((cxx + cyy) / 2 - half, 0)
            ang_from_north = math.degrees(0.5 * math.atan2(2 * cxy, cxx - cyy))
            axz.add_patch(Ellipse((e0, n0), 4 * math.sqrt(l2), 4 * math.sqrt(l1), angle=-ang_from_north,
                                  fill=False, color="tab:orange", lw=0.7))
            ellipses += 1
        axz.plot(0, 0, "k*", ms=12)
        span = max(max(abs(v) for v in dn + de), 1e-3) * 1.3
        axz.set_xlim(-span, span)
        axz.set_ylim(-span, span)
        axz.set_aspect("equal", adjustable="box")
        axz.set_xlabel("east error (m)")
        axz.set_ylabel("north error (m)")
        axz.set_title(f"Estimates around the {'true target' if target else 'mean'}, 2σ ellipses")
        axz.grid(alpha=0.3)
        errors = []
        if target:
            errors = [math.dist((e["position"]["x"], e["position"]["y"], e["position"]["z"]),
                                (target["x"], target["y"], target["z"])) for e in est]
            ax2.semilogy([e["last_sequence"] for e in est], errors, "o-", ms=3, color="tab:green")
            ax2.set_xlabel("last sample of the window (sequence)")
            ax2.set_ylabel("position error (m)")
            ax2.set_title("Localisation error against the true target")
            ax2.grid(alpha=0.3)
            summary.append(f"{len(est)} target estimates; median position error "
                           f"{sorted(errors)[len(errors) // 2]:.3g} m")
        else:
            ax2.set_axis_off()
            ax2.text(0.5, 0.5, "no truth in the recording", ha="center")
        fig.tight_layout()
        fig.savefig(os.path.join(out, "track.png"))
        plt.close(fig)
        figures.append(("track.png", "localisation: the pass, estimates with 2σ covariance ellipses, position error"))
        plotted["track.png"] = {"north": ex, "east": ey, "quality": q, "error_m": errors, "ellipses": ellipses}

    with open(os.path.join(out, "plotted.json"), "w") as f:
        json.dump(plotted, f)
    cal_lines = [f"v{s['version']} {s['method']} ({s['kind']}, rank {s['rank']}/{s['parameter_count']}, "
                 f"residual {s['residual_rms']:.4g})" for _, s in calibrations]
    with open(os.path.join(out, "index.html"), "w") as f:
        f.write("<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>magtensor report</title>"
                "<style>body{font-family:sans-serif;max-width:1150px;margin:auto}img{max-width:100%}</style>"
                "</head><body>\n")
        f.write(f"<h1>magtensor report: {html.escape(os.path.abspath(o.recording))}</h1>\n<ul>\n")
        for line in summary + ["calibrations: " + "; ".join(cal_lines) if cal_lines else "no calibration recorded"]:
            f.write(f"<li>{html.escape(line)}</li>\n")
        f.write("</ul>\n")
        for fname, caption in figures:
            f.write(f"<figure><img src=\"{fname}\" alt=\"{html.escape(caption)}\">"
                    f"<figcaption>{html.escape(caption)}</figcaption></figure>\n")
        f.write("</body></html>\n")
    print(json.dumps({"out": out, "figures": [f for f, _ in figures]}))
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except ReportError as e:
        print(f"magtensor-report: {e}", file=sys.stderr)
        sys.exit(2)
