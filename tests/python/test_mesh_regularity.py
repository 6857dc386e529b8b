"""impulse.mesh_regularity: tet quality and the edge volume factor."""
import os

import numpy as np

from impulse import mesh_regularity

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
REGULAR_TET = np.array([[1, 1, 1], [1, -1, -1], [-1, 1, -1], [-1, -1, 1]], dtype=float)


def test_the_regular_tet_has_quality_one_and_a_sliver_almost_none():
    assert np.isclose(mesh_regularity.mean_ratio_quality(REGULAR_TET, np.array([[0, 1, 2, 3]]))[0], 1.0)
    sliver = REGULAR_TET * [1, 1, 0.02]
    q = mesh_regularity.mean_ratio_quality(sliver, np.array([[0, 1, 2, 3]]))[0]
    assert 0 < q < 0.05


def test_a_lone_tet_gives_each_edge_four_times_its_vertices_volume():
    # Each vertex's lumped volume is V/4 and every edge touches the one tet: r_e = 4.
    r = mesh_regularity.edge_volume_factors(REGULAR_TET, np.array([[0, 1, 2, 3]]))
    assert r.shape == (6,) and np.allclose(r, 4.0)


def test_it_summarizes_a_scene_and_refuses_one_without_tets(capsys):
    assert mesh_regularity.main([os.path.join(ROOT, "scenes", "paper", "tennis_ball.json")]) == 0
    out = capsys.readouterr().out
    assert "tets; quality p1/p10/p50/p90/p99" in out and "log10 edge factor" in out
    s = mesh_regularity.summary(os.path.join(ROOT, "scenes", "paper", "tennis_ball.json"))
    assert s["tets"] > 1000 and 0 < s["quality"][0] < s["quality"][2] <= 1
    try:
        mesh_regularity.summary(os.path.join(ROOT, "scenes", "paper", "cloth_swing.json"))
    except SystemExit as e:
        assert "no tetrahedra" in str(e)
    else:
        raise AssertionError("a cloth scene was summarized")
