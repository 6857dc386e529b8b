"""A dataset of the states a network's own rollouts reach.

Each trajectory of a dataset is rolled out from its first frame by the network
(impulse.stepping.TorchStepper, which steps exactly as the C++ stepper does,
contact included), and its frames are replaced by the rollout's; meshes,
materials and the ground are kept. Training on it (with the physics loss, which
needs no reference solution) teaches the network the states its own errors lead
to, as the trainer's `rollout_steps` does, but computed once instead of in every
sample: the shipped solid network's rollouts of solid_impacts.h5 have inverted
tets in 1,276 of their 2,928 frames (docs/training.md).

    python3 -m impulse.rollout_dataset data/solid_impacts.h5 --weights assets/weights/momentum_gnn_solid.h5 \\
        --out data/solid_impacts_own.h5

A rollout that leaves the finite numbers ends there (its trajectory is shorter).
"""
import argparse
import sys

import numpy as np

import _impulse
from .stepping import TorchStepper
from .weights import load_weights


def roll_out(net, record, problem, line_search=True):
    """The record with its frames replaced by the network's rollout from frame 0
    (with the steppers' line search along the network's step unless line_search is False)."""
    stepper = TorchStepper(net, problem, line_search=line_search)
    t, x, v = record["times"][0], np.asarray(record["x"][0]), np.asarray(record["v"][0])
    times, xs, vs = [t], [x], [v]
    for _ in range(len(record["times"]) - 1):
        t, x, v = stepper.step(t, x, v)
        if not (np.isfinite(x).all() and np.isfinite(v).all()):
            break
        times.append(t), xs.append(x), vs.append(v)
    out = dict(record)
    out["times"], out["x"], out["v"] = times, xs, vs
    return out


def rollout_dataset(path, weights, out_path, log=print, line_search=True):
    d = dict(_impulse.read_dataset(path))
    problems = _impulse.StepProblem.all_from_dataset(path)
    net = load_weights(weights)
    trajectories = []
    for n, (record, problem) in enumerate(zip(d["trajectories"], problems)):
        trajectories.append(roll_out(net, record, problem, line_search))
        log(f"trajectory {n + 1}/{len(problems)}: {len(trajectories[-1]['times'])} frames")
    d["trajectories"] = trajectories
    _impulse.write_dataset(out_path, d)
    return trajectories


def main(argv=None):
    p = argparse.ArgumentParser(prog="python3 -m impulse.rollout_dataset", description=__doc__.split("\n\n")[0])
    p.add_argument("dataset")
    p.add_argument("--weights", required=True, help="the network that rolls out (a weights .h5)")
    p.add_argument("--out", required=True)
    p.add_argument("--no-line-search", action="store_true",
                   help="the network's own steps, without the steppers' line search along them")
    a = p.parse_args(argv)
    try:
        rollout_dataset(a.dataset, a.weights, a.out, line_search=not a.no_line_search)
    except (_impulse.DatasetError, _impulse.WeightsError, OSError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    print(f"wrote {a.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
