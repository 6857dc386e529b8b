"""Issue 22's corpus, the networks' half: the reference converges from the states
every shipped network hands it on every paper scene.

Each shipped network stepper (momentum-gnn, mgn, mgn-vp; the shipped weights for
the scene's body kind, default options) is rolled out on each paper scene, and from
its state after every 3rd of 30 steps (the Armadillo: after its 3rd step, where
the shipped solid network has inverted about 260 tets) `ie` takes one step at
tolerance 1e-6 with a cap of 200, as compare's reference and gap solves do. Every
solve must converge, within 30 Newton iterations except the buckling-crawl states
listed in CRAWL, which are held to the largest count measured on the hosts so far
plus 25 % (their counts are the ones most sensitive to a platform's rounding: the
build is -march=native, and another host's rounding moved one of them from 33 to
40; a regression past the bound fails, and the message names the state and its count).
The same numbers, and those of the pure networks (`line_search` off), are in
docs/physics.md, "Every shipped network on every paper scene"; they come from
`python3 -m impulse.reference_corpus --scene scenes/paper/S.json --networks
momentum-gnn,mgn,mgn-vp`. The states are regenerated here, not stored: they follow
the shipped weights, and the rollouts are bitwise the same for any thread count.
"""
import os

import pytest

import _impulse
from impulse import reference_corpus

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
NETWORKS = ["momentum-gnn", "mgn", "mgn-vp"]
SCENES = ["cloth_swing", "tennis_ball", "basket", "cloth_torus", "cloth_release", "cloth_torus_star", "armadillo"]
STEPS = {"armadillo": 3}  # the others 30
GOAL = 30
# The buckling crawl of docs/physics.md, "Hard start states", all in the Shifted
# mode on cloth draped over a torus: the states above the goal, and the one at it.
# The largest count of two hosts, the same solver and weights: 2026-12-21's
# (main 03b13c9 and 0327720: 45, 37, 33, 38, 30) and 2026-12-23's, an AVX-512
# AMD EPYC (main b0fe522: 44, 39, 40, 35, 30).
CRAWL = {
    ("cloth_torus", "momentum-gnn after 27"): 45,
    ("cloth_torus", "mgn-vp after 30"): 39,
    ("cloth_torus_star", "momentum-gnn after 27"): 40,
    ("cloth_torus_star", "mgn-vp after 30"): 38,
    ("cloth_torus_star", "mgn-vp after 27"): 30,
}


def bound(scene_name, label):
    measured = CRAWL.get((scene_name, label))
    return GOAL if measured is None else max(GOAL, measured + (measured + 3) // 4)  # + 25 %, rounded up


@pytest.mark.parametrize("network", NETWORKS)
@pytest.mark.parametrize("scene_name", SCENES)
def test_the_reference_converges_from_every_shipped_network_state(scene_name, network):
    scene = _impulse.load_scene(os.path.join(ROOT, "scenes", "paper", scene_name + ".json"))
    steps = STEPS.get(scene_name, 30)
    states = reference_corpus.network_states(scene, network, steps, 3)
    assert len(states) == steps // 3
    failures = []
    for state in states:
        stats, _ = reference_corpus.reference_solve(scene, state, 1e-6, 200)
        label = state[0]
        limit = bound(scene_name, label)
        if not stats["converged"]:
            failures.append(f"{label}: not converged after {stats['iterations']} iterations ({stats['stop_reason']})")
        elif stats["iterations"] > limit:
            failures.append(f"{label}: {stats['iterations']} Newton iterations (bound {limit}, goal {GOAL})")
    assert not failures, f"{scene_name}: " + "; ".join(failures)
