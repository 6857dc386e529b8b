"""Long rollouts of trained weights on the held-out trajectories of their datasets.

    python3 -m impulse.heldout_rollout --config python/configs/momentum_gnn_solid.json \
        --weights assets/weights/momentum_gnn_solid.h5 [--steps 500] [--json out.json]

Starting from each held-out trajectory's first frame (the same split as the
trainer, impulse.train.split_held_out), the network steps `steps` times exactly
as the C++ stepper does (impulse.stepping.TorchStepper: momentum step, network,
velocity projection for momentum-gnn and mgn-vp). Per trajectory it reports
whether every state is finite, the largest kinetic energy relative to the
largest of the dataset's own (implicit-Euler) frames, and the largest
bounding-box diagonal relative to the rest shape's. "Bounded" means finite,
kinetic energy at most 10 times the dataset's, and the body never more than 3
times its rest size. Exit code 1 when any rollout is not bounded.
"""
import argparse
import json
import sys

import numpy as np

from . import data, train
from .stepping import TorchStepper
from .weights import load_weights


def kinetic(masses, v):
    return 0.5 * float(np.sum(masses[:, None] * v * v))


def diagonal(x):
    return float(np.linalg.norm(x.max(0) - x.min(0)))


def roll_out(net, trajectory, steps, velocity_projection):
    stepper = TorchStepper(net, trajectory.problem, velocity_projection)
    masses = np.asarray(trajectory.model["masses"])
    t, x, v = trajectory.times[0], trajectory.x[0], trajectory.v[0]
    reference_kinetic = max(kinetic(masses, w) for w in trajectory.v) + 1e-12
    rest = diagonal(trajectory.rest)
    worst_kinetic, worst_size, finite = 0.0, 0.0, True
    for _ in range(steps):
        t, x, v = stepper.step(t, x, v)
        if not (np.isfinite(x).all() and np.isfinite(v).all()):
            finite = False
            break
        worst_kinetic = max(worst_kinetic, kinetic(masses, v) / reference_kinetic)
        worst_size = max(worst_size, diagonal(x) / rest)
    bounded = finite and worst_kinetic <= 10.0 and worst_size <= 3.0
    return {"trajectory": trajectory.index, "dataset": trajectory.path, "vertices": len(masses), "steps": steps,
            "finite": finite, "max_kinetic_ratio": worst_kinetic, "max_size_ratio": worst_size, "bounded": bounded}


def main(argv=None):
    p = argparse.ArgumentParser(prog="python3 -m impulse.heldout_rollout", description=__doc__.split("\n\n")[0])
    p.add_argument("--config", required=True, help="the training config (its datasets and held-out split)")
    p.add_argument("--weights", required=True)
    p.add_argument("--steps", type=int, default=500)
    p.add_argument("--json", help="also write the results here")
    p.add_argument("--only", help="comma-separated trajectory indices: roll out just these held-out ones")
    a = p.parse_args(argv)
    c = train.load_config(a.config, {})
    net = load_weights(a.weights)
    net.eval()
    trajectories = [t for path in c["datasets"] for t in data.load_trajectories(path)]
    _, held_out = train.split_held_out(trajectories, c["validation_fraction"], c["validation_split"] == "per_dataset")
    if a.only:
        wanted = {int(i) for i in a.only.split(",")}
        missing = wanted - {t.index for t in held_out}
        if missing:
            raise SystemExit(f"--only: {sorted(missing)} not among the held-out trajectories "
                             f"{[t.index for t in held_out]}")
        held_out = [t for t in held_out if t.index in wanted]
    vp = c["model"] == "momentum-gnn"
    results = []
    for tr in held_out:
        r = roll_out(net, tr, a.steps, vp)
        results.append(r)
        print(f"{tr.path} #{tr.index} ({r['vertices']} vertices): {a.steps} steps, finite {r['finite']}, "
              f"max kinetic {r['max_kinetic_ratio']:.3g} x the dataset's, max size {r['max_size_ratio']:.3g} x rest"
              f" -> {'bounded' if r['bounded'] else 'NOT BOUNDED'}", flush=True)
    if a.json:
        with open(a.json, "w") as f:
            json.dump(results, f, indent=1)
    bad = sum(not r["bounded"] for r in results)
    print(f"{len(results) - bad} of {len(results)} held-out rollouts bounded")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
