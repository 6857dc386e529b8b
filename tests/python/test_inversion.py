"""impulse.inversion: the signed volume ratio sees a reflected tet, and a
rollout's report counts the tets a trajectory inverts."""
import json
import os
import subprocess

import numpy as np
import pytest

import _impulse
from impulse import inversion

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
IMPULSE = os.path.join(ROOT, "build", "bin", "impulse")
SCENE = os.path.join(ROOT, "scenes", "examples", "bouncing_cube.json")


def test_volume_ratio_is_one_at_rest_and_negative_when_reflected():
    rest = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]])
    tets = np.array([[0, 1, 2, 3]])
    v0 = inversion.volume_ratios(rest, tets, np.ones(1))
    assert v0[0] == pytest.approx(1.0 / 6.0)
    reflected = rest.copy()
    reflected[3, 2] = -1.0  # the apex through the opposite face: same edge lengths
    assert inversion.volume_ratios(reflected, tets, v0)[0] == pytest.approx(-1.0)


def test_report_counts_the_tets_a_trajectory_inverts(tmp_path):
    out = tmp_path / "run"
    subprocess.run([IMPULSE, "run", SCENE, "--stepper", "ie", "--steps", "6", "--out", str(out), "--quiet"],
                   check=True)
    count, rows = inversion.report(SCENE, str(out / "trajectory.h5"), 0, 100)
    assert count > 0 and [r[0] for r in rows] == list(range(6))
    assert all(n_m == 0 and n_next == 0 and j_next > 0 for _, n_m, _, n_next, j_next in rows)
    # The same file with one frame's apex vertex pushed through: the report sees it.
    import h5py
    with h5py.File(out / "trajectory.h5", "r+") as f:
        x = f["frames/positions"][3]
        f["frames/positions"][3] = 2 * x.mean(0) - x  # point reflection: every tet inverted, edge lengths kept
    _, rows = inversion.report(SCENE, str(out / "trajectory.h5"), 2, 2)
    assert rows[0][3] == count and rows[0][4] < 0


def test_report_reads_every_solid_of_a_scene_with_several(tmp_path):
    # Two cubes: the second body's tets index vertices after the first's.
    scene = tmp_path / "two.json"
    box = {"type": "solid", "mesh": {"primitive": "box", "size": [0.2, 0.2, 0.2], "resolution": 0.1}}
    scene.write_text(json.dumps({"time": {"dt": 0.01, "steps": 2}, "gravity": [0, 0, 0], "bodies": [
        dict(box, name="a"), dict(box, name="b", transform={"translation": [1, 0, 0]})]}))
    out = tmp_path / "run"
    subprocess.run([IMPULSE, "run", str(scene), "--stepper", "ie", "--out", str(out), "--quiet"], check=True)
    count, rows = inversion.report(str(scene), str(out / "trajectory.h5"), 0, 1)
    bodies = _impulse.load_scene(str(scene)).model["bodies"]
    assert count == sum(len(b["tets"]) for b in bodies) and bodies[1]["first_vertex"] > 0
    # At rest and unmoved (no gravity): every tet of both cubes upright, J = 1.
    assert len(rows) == 2 and all(r[1] == 0 and r[3] == 0 and abs(r[4] - 1) < 1e-9 for r in rows)
