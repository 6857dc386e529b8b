"""The held-out optimality gap of one or more weights files, on the same states.

    python3 -m impulse.heldout_gap --config python/configs/momentum_gnn_solid_multiscale.json \
        --weights assets/weights/momentum_gnn_solid.h5 runs/momentum_gnn_solid_multiscale/weights.h5 \
        [--samples 64] [--seed 1] [--line-search] [--states held_out|training] [--json out.json]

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
optimization (the two about equal).
"""
import argparse
import json
import sys

from . import data, train
from .weights import load_weights


STATES = ("held_out", "training")


def heldout_gaps(c, weights_paths, samples, seed, line_search=False, states="held_out"):
    """{weights path: {"all": (median, p90, n), dataset path: (median, p90, n), ...}}
    on states of the held-out trajectories (or, with states="training", of the
    training ones)."""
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
        per = {}
        overall = train.validate(net, chosen, samples, seed, c["validation_tolerance"], c, per_dataset=per,
                                 line_search=line_search)
        out[w] = {"all": overall, **per}
    return out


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
    p.add_argument("--json")
    a = p.parse_args(argv)
    c = train.load_config(a.config, {})
    results = heldout_gaps(c, a.weights, a.samples, a.seed, a.line_search, a.states)
    for w, r in results.items():
        print(f"{w}: all {r['all'][0]:.4g} / {r['all'][1]:.4g} (median / p90, {r['all'][2]} states)")
        for d, (median, p90, n) in r.items():
            if d != "all":
                print(f"    {d}: {median:.4g} / {p90:.4g} ({n} states)")
    if a.json:
        with open(a.json, "w") as f:
            json.dump(results, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
