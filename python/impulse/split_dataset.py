"""The contact-free training problem of a dataset with a ground.

The neural steppers resolve contact outside the network: per vertex in the
momentum step and again on the network's output (docs/neural.md). What the
network itself should return is therefore the minimizer of eq. 9 about the
*contact-resolved* momentum step x_m, with the internal energy only:

    min_x 1/(2 dt^2) ||x - x_m||_M^2 + E_int(x)

(the paper's eq. 9; its x_m includes the contact impulse). Trained on a dataset's
own step problem, whose potential adds the ground's penalty and friction about
the collision-free momentum step, the network is instead asked for the coupled
implicit-Euler step, which depends on where the ground is, and the network has
no input that says so (docs/training.md, "Impacts for solids").

This module writes a copy of such a dataset that poses the right problem to the
unchanged trainer: no ground, and each frame's velocity replaced by

    v' = (x_m - x) / dt - dt g,

so that the copy's collision-free momentum step x + dt v' + dt^2 g is exactly
the original's contact-resolved x_m. Positions, meshes and materials are kept.
(The copy's velocities are not the motion's velocities: use it for training, not
for rollouts.)

    python3 -m impulse.split_dataset data/solid_impacts.h5 --out data/solid_impacts_split.h5
"""
import argparse
import sys

import numpy as np

import _impulse


def velocity_for_momentum_step(x, x_m, dt, gravity):
    """v' = (x_m - x) / dt - dt g: the velocity whose collision-free momentum
    step x + dt v' + dt^2 g is x_m."""
    return (x_m - x) / dt - dt * np.asarray(gravity, dtype=float)


def split_trajectory(record, problem):
    """The record with no ground and velocities whose momentum steps are the
    contact-resolved ones of `problem` (the record's own StepProblem)."""
    out = dict(record)
    out["ground"] = None
    velocities = []
    for t, x, v in zip(record["times"], record["x"], record["v"]):
        x, v = np.asarray(x), np.asarray(v)
        x_m = problem.momentum_step(t, x, v)
        velocities.append(velocity_for_momentum_step(x, x_m, record["dt"], record["external_acceleration"]))
    out["v"] = velocities
    return out


def split_dataset(path, out_path):
    d = _impulse.read_dataset(path)
    if not any(r["ground"] is not None for r in d["trajectories"]):
        raise SystemExit(f"{path}: no trajectory has a ground; nothing to split")
    problems = _impulse.StepProblem.all_from_dataset(path)
    d = dict(d)
    d["trajectories"] = [split_trajectory(r, p) if r["ground"] is not None else r
                         for r, p in zip(d["trajectories"], problems)]
    _impulse.write_dataset(out_path, d)
    return len(d["trajectories"])


def main(argv=None):
    p = argparse.ArgumentParser(prog="python3 -m impulse.split_dataset", description=__doc__.split("\n\n")[0])
    p.add_argument("dataset", help="a dataset .h5 with a ground (impulse dataset)")
    p.add_argument("--out", required=True, help="the contact-free copy to write")
    a = p.parse_args(argv)
    try:
        n = split_dataset(a.dataset, a.out)
    except (_impulse.DatasetError, OSError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    print(f"wrote {a.out}: {n} trajectories, momentum steps with contact resolved, no ground")
    return 0


if __name__ == "__main__":
    sys.exit(main())
