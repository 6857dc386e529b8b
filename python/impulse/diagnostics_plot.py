"""One column of `impulse run`'s diagnostics.csv over time, for several runs on
one set of axes (a bouncing ball's centre height, com_y; energies; contact).

    python3 -m impulse.diagnostics_plot out/tb_ie out/tb_gnn --column com_y \\
        --labels ie,momentum-gnn --out docs/scenes/tennis_ball_height.png

Each run is an output directory of `impulse run` (or its diagnostics.csv). Only
the csv module and matplotlib."""
import argparse
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read_column(run, column):
    """(t, values) of `column` from a run directory or a diagnostics.csv."""
    path = os.path.join(run, "diagnostics.csv") if os.path.isdir(run) else run
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        raise ValueError(f"{path}: no rows")
    if column not in rows[0]:
        raise ValueError(f"{path}: no column {column!r} (it has {', '.join(rows[0])})")
    return [float(r["t"]) for r in rows], [float(r[column]) for r in rows]


def plot(runs, column, labels, out, title=None):
    fig, ax = plt.subplots(figsize=(8, 3.5))
    for run, label in zip(runs, labels):
        t, y = read_column(run, column)
        ax.plot(t, y, label=label, linewidth=1.2)
    ax.set(xlabel="t (s)", ylabel=column, title=title or column)
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)


def main(argv=None):
    p = argparse.ArgumentParser(prog="python3 -m impulse.diagnostics_plot", description=__doc__.split("\n\n")[0])
    p.add_argument("runs", nargs="+", help="run directories (or diagnostics.csv files)")
    p.add_argument("--column", default="com_y")
    p.add_argument("--labels", help="comma-separated, one per run (default: the paths)")
    p.add_argument("--title")
    p.add_argument("--out", required=True, help="PNG file")
    a = p.parse_args(argv)
    labels = a.labels.split(",") if a.labels else a.runs
    if len(labels) != len(a.runs):
        p.error(f"--labels: {len(labels)} labels for {len(a.runs)} runs")
    try:
        plot(a.runs, a.column, labels, a.out, a.title)
    except (OSError, ValueError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    print(f"wrote {a.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
