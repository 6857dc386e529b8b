"""Inverted tetrahedra along a trajectory: per step, how many tets the momentum
step x_m (eq. 8, with its per-vertex contact) inverts and how many the stepper's
next state x_{n+1} keeps inverted, with the smallest volume ratio J = V / V_rest
of each. A diagnostic for solids under contact (docs/scenes.md, tennis_ball).

    python3 -m impulse.inversion scenes/paper/tennis_ball.json out/tb/trajectory.h5 --steps 28:50

MomentumGNN reads edge strains only, and a tet reflected through a face has the
same edge lengths as before, so the network cannot tell an inverted tet from an
upright one; this tool shows where a rollout first gets there."""
import argparse
import sys

import numpy as np

import _impulse


def volume_ratios(x, tets, rest_volumes):
    """J = V(x) / V(rest) per tet; J <= 0 is inverted (or flat)."""
    a, b, c, d = (x[tets[:, i]] for i in range(4))
    return np.einsum("ij,ij->i", np.cross(b - a, c - a), d - a) / 6.0 / rest_volumes


def scene_tets(scene):
    tets = [np.asarray(b["tets"]) for b in scene.model["bodies"] if len(b["tets"])]  # global vertex indices
    if not tets:
        raise SystemExit("the scene has no tetrahedra (no solid bodies)")
    return np.concatenate(tets)


def report(scene_path, trajectory_path, first, last):
    scene = _impulse.load_scene(scene_path)
    tets = scene_tets(scene)
    rest = np.asarray(scene.model["rest_positions"])
    rest_volumes = volume_ratios(rest, tets, np.ones(len(tets)))  # signed rest volumes (m^3)
    problem = _impulse.StepProblem.from_scene(scene)
    tr = _impulse.read_trajectory(trajectory_path)
    times, xs, vs = tr["times"], tr["positions"], tr["velocities"]
    if len(xs) and np.asarray(xs[0]).shape[0] != rest.shape[0]:
        raise SystemExit(f"{trajectory_path}: {np.asarray(xs[0]).shape[0]} vertices, the scene has {rest.shape[0]}")
    last = min(last, len(xs) - 2)
    rows = []
    for k in range(first, last + 1):
        x, v = np.asarray(xs[k]), np.asarray(vs[k])
        j_m = volume_ratios(problem.momentum_step(times[k], x, v), tets, rest_volumes)
        j_next = volume_ratios(np.asarray(xs[k + 1]), tets, rest_volumes)
        rows.append((k, int((j_m <= 0).sum()), float(j_m.min()), int((j_next <= 0).sum()), float(j_next.min())))
    return len(tets), rows


def main(argv=None):
    p = argparse.ArgumentParser(prog="python3 -m impulse.inversion", description=__doc__.split("\n\n")[0])
    p.add_argument("scene")
    p.add_argument("trajectory", help="a trajectory.h5 of that scene (impulse run)")
    p.add_argument("--steps", default="0:1000000", help="FIRST:LAST step (inclusive)")
    a = p.parse_args(argv)
    try:
        first, last = (int(s) for s in a.steps.split(":"))
    except ValueError:
        raise SystemExit(f"--steps: expected FIRST:LAST, got {a.steps!r}")
    count, rows = report(a.scene, a.trajectory, first, last)
    print(f"{count} tets; J = volume / rest volume")
    print("step  x_m inverted  x_m min J  next inverted  next min J")
    for k, n_m, j_m, n_next, j_next in rows:
        print(f"{k:4d}  {n_m:12d}  {j_m:9.3f}  {n_next:13d}  {j_next:10.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
