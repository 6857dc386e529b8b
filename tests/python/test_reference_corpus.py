"""impulse.reference_corpus: the reference's Newton iterations from network states."""
import json
import os

import numpy as np
import pytest

import _impulse
from impulse import reference_corpus

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))


def test_it_solves_the_reference_from_each_network_state_and_totals(capsys):
    scene = os.path.join(ROOT, "scenes", "examples", "spinning_cube.json")
    assert reference_corpus.main(["--scene", scene, "--networks", "momentum-gnn", "--steps", "2", "--every", "1"]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert [l.split()[:3] for l in lines[:2]] == [["momentum-gnn", "after", "1"], ["momentum-gnn", "after", "2"]]
    counts = [int(l.split()[3]) for l in lines[:2]]
    assert all(c > 0 for c in counts)
    assert lines[-1] == f"total {sum(counts)} iterations, 0 not converged"


def test_save_writes_states_that_load_back(tmp_path, capsys):
    scene = os.path.join(ROOT, "scenes", "examples", "spinning_cube.json")
    reference_corpus.main(["--scene", scene, "--networks", "momentum-gnn", "--steps", "2", "--every", "2",
                           "--save", str(tmp_path)])
    path, t, x, v = reference_corpus.load_state(str(tmp_path / "spinning_cube_momentum_gnn_after_2.npz"))
    assert path == scene and t > 0 and x.shape == v.shape and x.shape[1] == 3 and np.abs(v).max() > 0


# States of the shipped cloth MomentumGNN on cloth_torus_star (saved with
# `python3 -m impulse.reference_corpus --scene scenes/paper/cloth_torus_star.json
# --networks momentum-gnn --steps 27 --every 3 --save DIR`, 2026-12-20). From both,
# projected Newton crept along a nearly flat mode (steps of 2e-6 m, decreases of
# 1e-11 J) for 69 and 91 iterations: once the step was small each iteration tried
# the exact Hessian, CHOLMOD refused it, and the stall count (which hands such a
# solve to the Shifted mode after 5 slow iterations) was reset by the attempt.
# docs/physics.md, "Hard start states".
@pytest.mark.parametrize("name", ["cloth_torus_star_momentum_gnn_after_24", "cloth_torus_star_momentum_gnn_after_27"])
def test_the_reference_converges_within_thirty_iterations_from_a_saved_network_state(name):
    path, t, x, v = reference_corpus.load_state(os.path.join(ROOT, "tests", "data", "reference_states", name + ".npz"))
    scene = _impulse.load_scene(path)
    ie = _impulse.make_stepper("ie", json.dumps({"tolerance": 1e-6, "max_iterations": 200}))
    ie.step(scene, t, x, v)
    s = ie.last_stats
    assert s["converged"], s["stop_reason"]
    assert s["iterations"] <= 30, s["iterations"]
