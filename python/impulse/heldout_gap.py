"""The held-out optimality gap of one or more weights files, on the same states.

    python3 -m impulse.heldout_gap --config python/configs/momentum_gnn_solid_multiscale.json \
        --weights assets/weights/momentum_gnn_solid.h5 runs/momentum_gnn_solid_multiscale/weights.h5 \
        [--samples 64] [--seed 1] [--line-search] [--states held_out|training] [--bootstrap 2000] [--per-trajectory] [--json out.json]

The states are the trainer's (impulse.train.split_held_out of the config's
datasets, then impulse.train.validation_gaps: frames without noise, the IE
reference re-solved at the config's validation_tolerance), drawn with the same
seed for every weights file, so the numbers compare networks directly; this is
how docs/training.md decides whether new weights beat the shipped ones. Prints,
per weights file, the median and 90th percentile of the gap over all held-out
states and per dataset. With --line-search, the gap of the point the steppers'
line search along the network's step returns (their default; impulse.line_search).
With --states training, the same measurement on states of the training
trajectories instead: against the held-out numbers it says whether a network
is short of data (training gap far below held-out) or of capacity or
optimization (the two about equal). With --bootstrap N, each median comes
with its 90 % interval from N resamples of whole trajectories: the gap is
nearly constant along a trajectory, so the number of trajectories, not of
states, sets how well a median is known (--per-trajectory prints each
trajectory's median).
"""
import argparse
import json
import os
import sys

import numpy as np

from . import data, train
from .bootstrap import median_interval
from .weights import load_weights


STATES = ("held_out", "training")


def heldout_gaps(c, weights_paths, samples, seed, line_search=False, states="held_out", bootstrap=0):
    """{weights path: {"all": summary, dataset path: summary, ...}} on states of
    the held-out trajectories (or, with states="training", of the training
    ones); a summary is (median, p90, n), with bootstrap > 0 followed by the
    90 % interval of the median over trajectories (impulse.bootstrap) and the
    number of trajectories the states came from."""
    if states not in STATES:
        raise ValueError(f"states must be one of {STATES}, not {states!r}")
    trajectories = [t for path in c["datasets"] for t in data.load_trajectories(path)]
    training, held_out = train.split_held_out(trajectories, c["validation_fraction"],
                                              c["validation_split"] == "per_dataset")
    chosen = held_out if states == "held_out" else training
    out = {}
    for w in weights_paths:
        net = load_weights(w)
        net.eval()
        gaps = train.validation_gaps(net, chosen, samples, seed, c["validation_tolerance"], c, line_search,
                                     with_trajectory=True)
        parts = {"all": gaps, **{d: [g for g in gaps if g[0] == d] for d in dict.fromkeys(g[0] for g in gaps)}}
        out[w] = {name: summary(part, bootstrap) for name, part in parts.items()}
        out[w]["trajectories"] = per_trajectory(gaps)
    return out


def per_trajectory(gaps):
    """[(dataset path, trajectory index, median gap, states)] in dataset order."""
    by_trajectory = {}
    for path, gap, index in gaps:
        by_trajectory.setdefault((path, index), []).append(gap)
    return [(path, index, float(np.median(g)), len(g)) for (path, index), g in sorted(by_trajectory.items())]


def summary(gaps, bootstrap):
    """(median, p90, n[, low, high, trajectories]) of [(path, gap, index)]."""
    values = [g for _, g, _ in gaps]
    base = train.gap_summary(values)
    if not bootstrap:
        return base
    groups = [(path, index) for path, _, index in gaps]
    return base + median_interval(values, groups, resamples=bootstrap) + (len(set(groups)),)


def describe(s):
    text = f"{s[0]:.4g} / {s[1]:.4g} (median / p90, {s[2]} states"
    if len(s) > 3:
        text += f"; median's 90 % interval {s[3]:.3g}-{s[4]:.3g} over {s[5]} trajectories"
    return text + ")"


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--config", required=True)
    p.add_argument("--weights", nargs="+", required=True)
    p.add_argument("--samples", type=int, default=64)
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--line-search", action="store_true",
                   help="the gap after the steppers' line search along the network's step")
    p.add_argument("--states", choices=STATES, default="held_out",
                   help="states of the held-out trajectories (default) or of the training ones")
    p.add_argument("--bootstrap", type=int, default=0, metavar="N",
                   help="also the 90 %% interval of each median from N resamples of whole trajectories")
    p.add_argument("--per-trajectory", action="store_true", help="also each trajectory's median gap")
    p.add_argument("--json")
    a = p.parse_args(argv)
    c = train.load_config(a.config, {})
    results = heldout_gaps(c, a.weights, a.samples, a.seed, a.line_search, a.states, a.bootstrap)
    for w, r in results.items():
        print(f"{w}: all {describe(r['all'])}")
        for d, part in r.items():
            if d not in ("all", "trajectories"):
                print(f"    {d}: {describe(part)}")
        if a.per_trajectory:
            for path, index, median, n in r["trajectories"]:
                print(f"    {os.path.basename(path)} #{index}: median {median:.4g} ({n} states)")
    if a.json:
        with open(a.json, "w") as f:
            json.dump(results, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
