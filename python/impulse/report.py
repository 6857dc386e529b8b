"""Figures and report.md of an `impulse compare` directory (summary.json,
series.csv): momentum over time (the paper's Figure 5), centre-of-mass drift,
error against the reference over time, and speed against error.

    python3 -m impulse.report DIR
"""
import csv
import json
import math
import os
import sys
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from .output_files import exit_on_output_failure, save_figure, write_text  # noqa: E402


def load(directory):
    with open(os.path.join(directory, "summary.json")) as f:
        summary = json.load(f)
    series = defaultdict(lambda: defaultdict(list))
    with open(os.path.join(directory, "series.csv")) as f:
        for row in csv.DictReader(f):
            s = series[row["label"]]
            for k, v in row.items():
                if k != "label":
                    s[k].append(float(v))
    return summary, series


def norm3(s, a, b, c):
    return [math.sqrt(x * x + y * y + z * z) for x, y, z in zip(s[a], s[b], s[c])]


def main_labels(summary):
    return [k for k, v in summary["steppers"].items() if not v.get("speed_error_only")]


def figures(directory, summary, series):
    labels = main_labels(summary)
    fig, ax = plt.subplots(1, 2, figsize=(10, 3.6))
    for lab in labels:
        s = series[lab]
        ax[0].plot(s["t"], norm3(s, "px", "py", "pz"), label=lab)
        ax[1].plot(s["t"], norm3(s, "Lx", "Ly", "Lz"), label=lab)
    ax[0].set(xlabel="t (s)", ylabel="|P| (kg m/s)", title="linear momentum")
    ax[1].set(xlabel="t (s)", ylabel="|L| about the centre of mass (kg m^2/s)", title="angular momentum")
    ax[0].legend(fontsize=8)
    fig.tight_layout()
    save_figure(fig, os.path.join(directory, "momentum.png"), dpi=100)
    plt.close(fig)

    for name, key, ylabel in (("com_drift.png", "com_drift", "centre-of-mass drift (m)"),
                              ("error.png", "rmse", "position RMSE / bounding-box diagonal")):
        fig, ax = plt.subplots(figsize=(6, 3.6))
        for lab in labels:
            s = series[lab]
            ys = [max(y, 1e-18) for y in s[key]]
            ax.plot(s["t"][1:], ys[1:], label=lab)
        ax.set_yscale("log")
        ax.set(xlabel="t (s)", ylabel=ylabel)
        ax.legend(fontsize=8)
        fig.tight_layout()
        save_figure(fig, os.path.join(directory, name), dpi=100)
        plt.close(fig)

    speed_error_figure(directory, summary)


SPEED_ERROR_AXES = (("rmse_vs_reference", "all", "RMSE vs reference (all steps)"),
                    ("rmse_vs_converged", "all", "RMSE vs converged reference (all steps)"),
                    ("optimality_gap", "median", "optimality gap (median)"))


def speed_error_axes(summary):
    """The error measures this summary has (no converged reference: two)."""
    return [a for a in SPEED_ERROR_AXES if a[0] != "rmse_vs_converged" or "converged_reference" in summary]


def families(summary):
    """{family: [(ms, entry, label)] sorted by ms}: the curves of the speed-error plot."""
    out = defaultdict(list)
    for lab, v in summary["steppers"].items():
        ms = v["ms_per_step"]["median"]
        if ms is not None:
            out[v.get("family", v["name"])].append((ms, v, lab))
    return {f: sorted(points, key=lambda p: p[0]) for f, points in out.items()}


NEURAL_FAMILIES = ("momentum-gnn", "mgn", "mgn-vp")
CLASSICAL_FAMILIES = ("ie", "ie-qn")


def neural_speedup(summary, key, field):
    """The speed of the best network setting against the classical ones on one
    error measure: for each network setting n, the fastest ie / ie-qn setting c
    whose error is at most n's, and the ratio ms_c / ms_n (above 1: the network
    is faster at no more error; inf: no classical setting is as accurate).
    Returns (n, c, ratio) for the n with the largest ratio (c None for inf), or
    None when no network or no classical setting has this measure."""
    def points(families):
        out = []
        for lab, v in summary["steppers"].items():
            ms, err = v["ms_per_step"]["median"], v.get(key, {}).get(field)
            if v.get("family", v["name"]) in families and ms is not None and err is not None \
                    and math.isfinite(err) and ms > 0:
                out.append((lab, ms, err))
        return out
    classical = points(CLASSICAL_FAMILIES)
    if not classical:  # e.g. the gap of a step whose IE solution is the momentum step: no comparison
        return None
    best = None
    for lab, ms, err in points(NEURAL_FAMILIES):
        as_accurate = [c for c in classical if c[2] <= err]
        if as_accurate:
            c = min(as_accurate, key=lambda c: c[1])
            candidate = (lab, c[0], c[1] / ms)
        else:
            candidate = (lab, None, math.inf)
        if best is None or candidate[2] > best[2]:
            best = candidate
    return best


def speedup_sentence(summary, key, field, name):
    best = neural_speedup(summary, key, field)
    if best is None:
        return None
    lab, classical, ratio = best
    if classical is None:
        return f"Against {name}, `{lab}` is more accurate than every ie and ie-qn setting."
    ms = lambda x: fmt(summary["steppers"][x]["ms_per_step"]["median"])
    return (f"Against {name}, the best network setting is `{lab}` ({ms(lab)} ms/step); the fastest ie or ie-qn "
            f"setting of equal or lower error is `{classical}` ({ms(classical)} ms/step): the network is "
            f"{fmt(ratio)}x its speed.")


def speed_error_figure(directory, summary):
    """ms/step against each error measure, one curve per stepper family, the
    settings on summary.json's Pareto front ringed."""
    measures = speed_error_axes(summary)
    fig, axes = plt.subplots(1, len(measures), figsize=(5.5 * len(measures), 4.2))
    front = summary.get("pareto", {})
    for ax, (key, field, ylabel) in zip(axes, measures):
        on_front = set(front.get(f"{key}_{field}", []))
        for family, points in families(summary).items():
            pts = [(ms, v[key][field], lab) for ms, v, lab in points if v.get(key, {}).get(field) is not None]
            if not pts:
                continue
            xs, ys = [p[0] for p in pts], [max(p[1], 1e-18) for p in pts]
            line, = ax.plot(xs, ys, marker="o", label=family)
            for x, y, (_, _, lab) in zip(xs, ys, pts):
                if lab in on_front:
                    ax.scatter([x], [y], s=120, facecolors="none", edgecolors=line.get_color())
                ax.annotate(lab[len(family):].strip() or lab, (x, y), fontsize=6, xytext=(3, 3),
                            textcoords="offset points")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set(xlabel="ms per step (median)", ylabel=ylabel, title="speed against error (ringed: Pareto front)")
        ax.legend(fontsize=7)
    fig.tight_layout()
    save_figure(fig, os.path.join(directory, "speed_error.png"), dpi=100)
    plt.close(fig)


def fmt(x, spec=".3g"):
    return "n/a" if x is None else format(x, spec)


def report(directory, summary):
    lines = [f"# Comparison: {summary['scene']}", "",
             f"{summary['steps']} steps of {summary['dt']:.6g} s; reference: IE at tolerance "
             f"{summary['reference']['tolerance']:g}.", "",
             "| stepper | ms/step (median) | fps | P drift (rel) | L drift (rel) | COM drift (m) | RMSE h1 | RMSE h50 | RMSE all | RMSE vs converged (all) | gap median | gap p90 | gap vs ie-constrained (median) | max penetration (m) | finite |",
             "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|"]
    for lab, v in summary["steppers"].items():
        applicable = v.get("momentum_drift_applicable", True)
        drift = lambda d: fmt(d["max_rel"], ".2e") if applicable else "n/a"
        lines.append("| " + " | ".join([
            lab, fmt(v["ms_per_step"]["median"]), fmt(v["fps"]), drift(v["linear_momentum_drift"]),
            drift(v["angular_momentum_drift"]), fmt(v["com_drift_max"], ".2e"),
            fmt(v["rmse_vs_reference"]["h1"], ".2e"), fmt(v["rmse_vs_reference"]["h50"], ".2e"),
            fmt(v["rmse_vs_reference"]["all"], ".2e"), fmt(v.get("rmse_vs_converged", {}).get("all"), ".2e"),
            fmt(v["optimality_gap"]["median"]),
            fmt(v["optimality_gap"]["p90"]), fmt(v.get("optimality_gap_constrained", {}).get("median")),
            fmt(v["penetration_max"], ".2e"), "yes" if v["finite"] else "NO"]) + " |")
    skipped = [f"`{lab}` {g.get('samples', 0)} measured, {g.get('skipped_unconverged_reference', 0)} skipped "
               f"(IE did not converge), {g.get('skipped_budget', 0)} skipped (gap budget), "
               f"{fmt(g.get('seconds'), '.3g')} s"
               for lab, g in ((lab, v["optimality_gap"]) for lab, v in summary["steppers"].items())
               if g.get("skipped_unconverged_reference", 0) or g.get("skipped_budget", 0)]
    if skipped:
        lines += ["", "Gap samples: " + "; ".join(skipped) + "."]
    conv = summary.get("converged_reference")
    if conv:
        halving = conv.get("halving_change")
        tested = halving is not None and math.isfinite(halving)
        lines += ["", f"Converged reference: {conv['scheme']} at dt/{conv['substeps']}; " +
                  (f"halving its sub-step changed the positions by {fmt(halving, '.2g')} of the motion"
                   f"{'' if conv['converged'] else ' (above the threshold: not converged)'}; " if tested else
                   "the sub-step was given (--converged-substeps), not tested by halving; ") +
                  f"implicit Euler at the scene's dt is {fmt(conv['reference_rmse_vs_converged_all'], '.2e')} "
                  "(RMSE, all steps) from it."]
    front = summary.get("pareto", {})
    for key, field, name in speed_error_axes(summary):
        labels = front.get(f"{key}_{field}")
        if labels is not None:
            lines += ["", f"On the Pareto front of ms/step against {name}: " +
                      (", ".join(f"`{lab}`" for lab in labels) or "none") + "."]
        sentence = speedup_sentence(summary, key, field, name)
        if sentence:
            lines += ["", sentence]
    lines += ["", "Drift is relative to M R/dt (linear) and M R^2/dt (angular); n/a where pins or "
              "contact exchange momentum. Optimality gap: (Phi(x) - Phi(x_IE)) / (Phi(x_m) - Phi(x_IE)).", "",
              "![momentum](momentum.png)", "", "![centre-of-mass drift](com_drift.png)", "",
              "![error](error.png)", "", "![speed against error](speed_error.png)", ""]
    write_text(os.path.join(directory, "report.md"), "\n".join(lines))


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) != 1:
        print(__doc__)
        return 2
    summary, series = load(argv[0])

    def write():
        figures(argv[0], summary, series)
        report(argv[0], summary)
        return 0
    return exit_on_output_failure("impulse.report", write)


if __name__ == "__main__":
    sys.exit(main())
