"""The neural steppers' contact splitting with a perfect network.

A neural step (docs/neural.md) is: the momentum step with per-vertex contact
(x_m), the network, then the per-vertex penalty solve on the network's output
(`separate`), repeated `contact_iterations` times from x_m plus the contact
displacement so far. This module runs that same scheme with the network
replaced by what it is trained to return, the exact minimizer of eq. 9 about
x_m with the internal energy only,

    x_net = argmin_x 1/(2 dt^2) ||x - x_m||_M^2 + E_int(x),

solved by Newton (StepProblem.solve on the scene without its colliders, with the
start velocity shifted so that its collision-free momentum step is x_m). What it
shows is the splitting's own error, apart from the network's: where a scene
fails with this "network", no training can fix it; where it holds and the
trained network does not, the network is the problem.

    python3 -m impulse.exact_split scenes/paper/tennis_ball.json --contact-iterations 4 --steps 60
    python3 -m impulse.exact_split SCENE --from-trajectory out/ie/trajectory.h5 --frame 150 --steps 15

prints, per step, the centre of mass's vertical velocity and height, the
inverted tets of x_{n+1} (count and smallest J = V / V_rest), the contact passes
taken and the smallest J of the last pass's target x_m + contact displacement
(what a network would read). `--from-trajectory` starts from a frame of another
stepper's rollout, e.g. implicit Euler's ball at rest.

What the passes and the spread (`--contact-spread-rings`) do for a body resting
on few vertices, and the bound one per-vertex pass puts on its support, is in
docs/neural.md, "Spread contact impulses".

With `--gaps`, each step also gets the optimality gap of the scheme's result
against the coupled implicit-Euler step from the same state, as `impulse
compare` measures it (the scene's full potential, contact included; eval/
comparison.cpp): the part of a neural stepper's gap on a contact scene that
is the splitting's, which no network can remove."""
import argparse
import json
import os
import sys
import tempfile

import numpy as np

import _impulse
from .inversion import scene_tets, volume_ratios
from .split_dataset import velocity_for_momentum_step
from .stepping import contact_momentum_step, contact_spread, joined_displacement


def without_colliders(scene_path):
    """The scene file with its colliders (and contact settings) removed, loaded."""
    with open(scene_path) as f:
        s = json.load(f)
    s.pop("colliders", None)
    s.pop("contact", None)
    with tempfile.TemporaryDirectory() as d:
        for b in s.get("bodies", []):  # mesh files resolve against the scene's folder
            mesh = b.get("mesh", {})
            if isinstance(mesh.get("file"), str):
                mesh["file"] = os.path.join(os.path.dirname(os.path.abspath(scene_path)), mesh["file"])
        path = os.path.join(d, os.path.basename(scene_path))
        with open(path, "w") as f:
            json.dump(s, f)
        return _impulse.load_scene(path)


class ExactSplitStepper:
    """Steps a scene as the neural steppers do, with the exact eq. 9 minimizer as the network."""

    def __init__(self, scene_path, contact_iterations=1, tolerance=1e-8, contact_spread_rings=0):
        self.scene = _impulse.load_scene(scene_path)
        self.problem = _impulse.StepProblem.from_scene(self.scene)
        self.spread = contact_spread(self.problem, contact_spread_rings)
        self.free = _impulse.StepProblem.from_scene(without_colliders(scene_path))
        self.dt = self.scene.model["dt"]
        self.gravity = self.scene.model["gravity"]
        self.contact_iterations, self.tolerance = contact_iterations, tolerance
        self.last_passes, self.last_target = 0, None  # of the latest step: passes taken, last pass's x_m

    def network(self, t, x, x_m):
        """argmin 1/(2 dt^2)||y - x_m||_M^2 + E_int(y): the free problem's step from a
        velocity whose collision-free momentum step x + dt v + dt^2 g is x_m."""
        v_shifted = velocity_for_momentum_step(x, x_m, self.dt, self.gravity)
        return np.asarray(self.free.solve(t, x, v_shifted, self.tolerance)[1])

    def step(self, t, x, v):
        pinned = self.problem.pinned_mask(t + self.dt)
        x_m = contact_momentum_step(self.problem, self.spread, t, x, v, pinned)
        for passes in range(1, self.contact_iterations + 1):
            self.last_passes, self.last_target = passes, x_m
            predicted = self.network(t, x, x_m)
            separated = self.problem.contact_after_network(t, x, v, predicted)
            displacement = separated - predicted
            if not displacement.any():
                break
            x_m = x_m + joined_displacement(self.spread, displacement, pinned)
        return t + self.dt, separated, (separated - x) / self.dt


def step_gap(problem, t, x, v, y, tolerance=1e-8):
    """(Phi(y) - Phi(x_IE)) / (Phi(x_m) - Phi(x_IE)) on the full step problem from
    (t, x, v), as impulse compare's gap; NaN where the momentum step is already
    optimal (no span) or the implicit-Euler solve raises. Unlike compare, a
    solve that stops at Newton's iteration cap is used as it is: the binding's
    StepProblem.solve does not report convergence."""
    phi = problem.potential(t, x, v, y)
    phi_m = problem.potential(t, x, v, problem.momentum_step(t, x, v))
    try:
        x_ie = problem.solve(t, x, v, tolerance)[1]
    except RuntimeError:
        return float("nan")
    phi_ie = problem.potential(t, x, v, x_ie)
    if not phi_m - phi_ie > 1e-14 * max(1.0, abs(phi_m)):
        return float("nan")
    return (phi - phi_ie) / (phi_m - phi_ie)


def main(argv=None):
    p = argparse.ArgumentParser(prog="python3 -m impulse.exact_split", description=__doc__.split("\n\n")[0])
    p.add_argument("scene", help="a scene with colliders (solids and shells; the inversion columns are for solids)")
    p.add_argument("--contact-iterations", type=int, default=1)
    p.add_argument("--contact-spread-rings", type=int, default=0,
                   help="spread the contact displacements fed back over k-rings (the stepper option contact_spread_rings)")
    p.add_argument("--steps", type=int, default=60)
    p.add_argument("--from-trajectory", metavar="TRAJECTORY", help="start from a frame of this trajectory.h5 of the scene")
    p.add_argument("--frame", type=int, default=0, help="with --from-trajectory: the frame to start from")
    p.add_argument("--gaps", action="store_true",
                   help="also each step's optimality gap against the coupled implicit-Euler step (one solve a step)")
    a = p.parse_args(argv)
    if a.contact_iterations < 1:
        p.error("--contact-iterations must be at least 1")
    if a.contact_spread_rings < 0:
        p.error("--contact-spread-rings must be 0 or more")
    try:
        stepper = ExactSplitStepper(a.scene, a.contact_iterations, contact_spread_rings=a.contact_spread_rings)
        t, x, v = start_state(stepper.scene, a.from_trajectory, a.frame)
    except (_impulse.SceneError, OSError, ValueError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    model = stepper.scene.model
    has_tets = any(len(b["tets"]) for b in model["bodies"])  # shells only: no inversion columns
    tets = scene_tets(stepper.scene) if has_tets else None
    rest = np.asarray(model["rest_positions"])
    rest_volumes = volume_ratios(rest, tets, np.ones(len(tets))) if has_tets else None
    m = np.asarray(model["masses"])
    print("step  com_vy (m/s)  com_y (m)  inverted  min J  passes  target min J" + ("      gap" if a.gaps else ""))
    gaps = []
    for n in range(a.steps):
        t0, x0, v0 = t, x, v
        t, x, v = stepper.step(t, x, v)
        if has_tets:
            j = volume_ratios(x, tets, rest_volumes)
            j_target = volume_ratios(stepper.last_target, tets, rest_volumes).min()
            inversion = f"{int((j <= 0).sum()):8d}  {j.min():6.3f}"
        else:
            inversion, j_target = f"{'-':>8}  {'-':>6}", float("nan")
        gap = ""
        if a.gaps:
            gaps.append(step_gap(stepper.problem, t0, x0, v0, x))
            gap = f"  {gaps[-1]:7.4f}"
        print(f"{n:4d}  {(m * v[:, 1]).sum() / m.sum():12.3f}  {(m * x[:, 1]).sum() / m.sum():9.4f}"
              f"  {inversion}  {stepper.last_passes:6d}  {j_target:12.3f}{gap}", flush=True)
    if a.gaps:
        measured = [g for g in gaps if np.isfinite(g)]
        print(f"gap median {np.median(measured) if measured else float('nan'):.4g} over {len(measured)} "
              f"of {len(gaps)} steps (the rest had no span or a failed solve)")
    return 0


def start_state(scene, trajectory_path, frame):
    """(t, x, v): the scene's initial state, or frame `frame` of a trajectory of it."""
    if trajectory_path is None:
        return 0.0, np.asarray(scene.x0), np.asarray(scene.v0)
    tr = _impulse.read_trajectory(trajectory_path)
    frames = len(tr["positions"])
    if not 0 <= frame < frames:
        raise ValueError(f"{trajectory_path}: --frame {frame} is outside its {frames} frames (0..{frames - 1})")
    x = np.asarray(tr["positions"][frame])
    if x.shape != np.asarray(scene.x0).shape:
        raise ValueError(f"{trajectory_path}: {x.shape[0]} vertices, the scene has {np.asarray(scene.x0).shape[0]}")
    return float(tr["times"][frame]), x, np.asarray(tr["velocities"][frame])


if __name__ == "__main__":
    sys.exit(main())
