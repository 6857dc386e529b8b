"""How many Newton iterations the reference needs from network states (issue 22).

    python3 -m impulse.reference_corpus --scene scenes/paper/cloth_torus.json \\
        [--networks momentum-gnn,mgn] [--steps 30] [--every 3] [--tolerance 1e-6] [--cap 200] \\
        [--network-options '{"line_search": false}'] [--ie-options '{"projection": "shifted"}'] [--trace] \\
        [--save DIR]

Rolls each network (shipped weights for the scene's body kind) out for --steps
steps, and from its state after every --every steps takes one `ie` step at
--tolerance with an iteration cap of --cap, as compare's reference and gap
solves do. Prints one line per state (iterations, stop reason, Shifted-mode
iterations, rejected steps, seconds) and the totals; --trace adds one line per
Newton iteration. --network-options are added to the networks' stepper options
(`{"line_search": false}`: the pure networks' states, the harder ones), --ie-options
to the reference's. --save writes each state to DIR/<scene>_<label>.npz (t, x, v and the
scene's path), the form of the fixtures in tests/data/reference_states/. The small hard states
(noise, compressed and folded cloth, a flattened tet) are in CI:
tests/sim/test_reference_start_corpus.cpp.
"""
import argparse
import json
import os
import sys
import time

import numpy as np

import _impulse

ROOT = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
ASSETS = os.path.join(ROOT, "assets", "weights")


def weights_for(network, scene):
    body = "cloth" if scene.model["bodies"][0]["kind"] == "shell" else "solid"
    stem = "momentum_gnn" if network == "momentum-gnn" else "mgn"
    return os.path.normpath(os.path.join(ASSETS, f"{stem}_{body}.h5"))


def network_states(scene, network, steps, every, options=None):
    """[(label, t, x, v)] after every `every` steps of the network's rollout."""
    stepper = _impulse.make_stepper(network, json.dumps({"weights": weights_for(network, scene), **(options or {})}))
    t, x, v = 0.0, scene.x0, scene.v0
    states = []
    for k in range(1, steps + 1):
        t, x, v = stepper.step(scene, t, x, v)
        if k % every == 0:
            states.append((f"{network} after {k}", t, x.copy(), v.copy()))
    return states


def reference_solve(scene, state, tolerance, cap, options=None):
    """One `ie` step from the state: (last_stats, seconds)."""
    _, t, x, v = state
    ie = _impulse.make_stepper("ie", json.dumps({"tolerance": tolerance, "max_iterations": cap, **(options or {})}))
    t0 = time.time()
    ie.step(scene, t, x, v)
    return ie.last_stats, time.time() - t0


def save_state(directory, scene_path, state):
    label, t, x, v = state
    os.makedirs(directory, exist_ok=True)
    stem = os.path.splitext(os.path.basename(scene_path))[0]
    path = os.path.join(directory, f"{stem}_{label}".replace(" ", "_").replace("-", "_") + ".npz")
    np.savez_compressed(path, t=t, x=x, v=v, scene=os.path.relpath(os.path.abspath(scene_path), ROOT))
    return path


def load_state(path):
    """(scene path, t, x, v) of a state saved by --save."""
    f = np.load(path)
    return os.path.join(ROOT, str(f["scene"])), float(f["t"]), f["x"], f["v"]


def print_trace(trace):
    for k, r in enumerate(trace):
        kind = "exact" if r["exact"] else ("shifted" if r["shift"] >= 0 else "projected")
        print(f"  {k + 1:3d} {kind:9s} shift {r['shift']:9.3g} |g| {r['gradient_inf']:9.3g} |dx| {r['step_inf']:9.3g} "
              f"alpha {r['alpha']:6.3g} decrease {r['decrease']:10.3g} chords {r['chord_steps']}")


def main(argv=None):
    p = argparse.ArgumentParser(prog="python3 -m impulse.reference_corpus", description=__doc__.split("\n\n")[0])
    p.add_argument("--scene", required=True)
    p.add_argument("--networks", default="momentum-gnn,mgn")
    p.add_argument("--steps", type=int, default=30)
    p.add_argument("--every", type=int, default=3)
    p.add_argument("--tolerance", type=float, default=1e-6)
    p.add_argument("--cap", type=int, default=200)
    p.add_argument("--network-options", type=json.loads, default={}, help="JSON added to the networks' options")
    p.add_argument("--ie-options", type=json.loads, default={}, help="JSON added to the reference's options")
    p.add_argument("--trace", action="store_true", help="one line per Newton iteration")
    p.add_argument("--save", metavar="DIR", help="write each state to DIR/<scene>_<label>.npz")
    a = p.parse_args(argv)
    if a.steps < 1 or a.every < 1 or a.cap < 1:
        raise SystemExit("--steps, --every and --cap must be positive")
    scene = _impulse.load_scene(a.scene)
    total, unconverged = 0, 0
    for network in a.networks.split(","):
        for state in network_states(scene, network, a.steps, a.every, a.network_options):
            if a.save:
                save_state(a.save, a.scene, state)
            s, seconds = reference_solve(scene, state, a.tolerance, a.cap, a.ie_options)
            if a.trace:
                print_trace(s["newton_trace"])
            shifted = sum(1 for r in s["newton_trace"] if r["shift"] >= 0 and not r["exact"])
            rejected = sum(1 for r in s["newton_trace"] if r["alpha"] == 0)
            total += s["iterations"]
            unconverged += not s["converged"]
            print(f"{state[0]:24s} {s['iterations']:4d} iterations, {s['stop_reason']:9s} shifted {shifted:3d}, "
                  f"rejected {rejected:3d}, {seconds:.1f} s", flush=True)
    print(f"total {total} iterations, {unconverged} not converged")
    return 0


if __name__ == "__main__":
    sys.exit(main())
