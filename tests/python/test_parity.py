"""The PyTorch models and the C++ steppers agree to float rounding on the same
weights and inputs, for tets and shells, with and without velocity projection,
and with and without the line search along the network's step (off where the
network itself is compared: random weights' steps are mostly cut away by it)."""
import json
import os

import numpy as np
import pytest
import torch

import impulse
from impulse import geometry
from impulse.model import VOLUME_FACTOR, VOLUME_RATIO, prepare_graph
from impulse.mesh_regularity import edge_volume_factors
from impulse.stepping import TorchStepper
from impulse.weights import load_weights, save_weights
import _impulse

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))


def scene_file(tmp_path, body, ground=False):
    if body == "solid":
        mesh = {"primitive": "box", "size": [0.2, 0.2, 0.2], "resolution": 0.07}
    else:
        mesh = {"primitive": "sheet", "size": [0.4, 0.4], "resolution": 0.08}
    scene = {"time": {"dt": 0.01, "steps": 2}, "gravity": [0, -9.81, 0],
             "bodies": [{"type": body, "mesh": mesh,
                         "initial_velocity": {"linear": [0.3, 0.1, -0.2], "angular": [0.5, 1.5, -1.0]},
                         "initial_deformation": {"type": "twist", "rate": 1.0}}]}
    if ground:  # cuts through the body's lowest vertices: contact in both solves
        scene["colliders"] = [{"type": "plane", "point": [0, -0.09, 0], "normal": [0, 1, 0]}]
        scene["contact"] = {"thickness": 0.01}
        if body == "shell":
            scene["colliders"][0]["normal"] = [0, 0.6, 0.8]
            scene["colliders"][0]["point"] = [0, 0, -0.15]
    p = tmp_path / f"{body}.json"
    p.write_text(json.dumps(scene))
    return str(p)


@pytest.mark.parametrize("kind,projection,line_search",
                         [("momentum-gnn", True, False), ("momentum-gnn", False, False), ("mgn", True, False),
                          ("mgn", False, False), ("momentum-gnn", True, True)])  # these mgn steps are uphill
@pytest.mark.parametrize("body", ["solid", "shell"])
def test_torch_matches_cpp(tmp_path, kind, body, projection, line_search):
    weights = str(tmp_path / "w.h5")
    _impulse.write_random_weights(weights, kind, body, 16, 3, seed=4, scale=0.3)
    scene = impulse.load_scene(scene_file(tmp_path, body))
    cpp = impulse.make_stepper(kind, json.dumps({"weights": weights, "velocity_projection": projection,
                                                 "line_search": line_search}))
    problem = impulse.StepProblem.from_scene(scene)
    torch_stepper = TorchStepper(load_weights(weights), problem, velocity_projection=projection,
                                 line_search=line_search)
    t, x, v = 0.0, scene.x0, scene.v0
    t1, x1, v1 = cpp.step(scene, t, x, v)
    t2, x2, v2 = torch_stepper.step(t, x, v)
    x_m = problem.momentum_step(t, x, v)
    correction = np.abs(x1 - x_m).max()
    assert correction > (1e-6 if line_search else 1e-4), "the network must change the momentum step"
    assert np.abs(x1 - x2).max() <= 1e-5 * correction
    dv = np.abs(v1 - (x_m - x) / 0.01).max()
    assert np.abs(v1 - v2).max() <= 1e-5 * dv


@pytest.mark.parametrize("body", ["solid", "shell"])
@pytest.mark.parametrize("contact_after_network,contact_iterations,rings,line_search",
                         [(True, 1, 0, False), (False, 1, 0, False), (True, 3, 0, False), (True, 3, 2, False),
                          (False, 1, 1, False), (True, 3, 2, True)])
def test_torch_matches_cpp_with_contact(tmp_path, body, contact_after_network, contact_iterations, rings,
                                        line_search):
    weights = str(tmp_path / "w.h5")
    _impulse.write_random_weights(weights, "momentum-gnn", body, 16, 3, seed=4, scale=0.3)
    scene = impulse.load_scene(scene_file(tmp_path, body, ground=True))
    options = {"weights": weights, "contact_after_network": contact_after_network, "line_search": line_search}
    cpp = impulse.make_stepper("momentum-gnn", json.dumps({**options, "contact_iterations": contact_iterations,
                                                            "contact_spread_rings": rings}))
    problem = impulse.StepProblem.from_scene(scene)
    assert problem.has_contact
    torch_stepper = TorchStepper(load_weights(weights), problem, contact_after_network=contact_after_network,
                                 contact_iterations=contact_iterations, contact_spread_rings=rings,
                                 line_search=line_search)
    t, x, v = 0.0, scene.x0, scene.v0
    t1, x1, v1 = cpp.step(scene, t, x, v)
    if contact_iterations > 1 or rings:  # passes and spread change the step (else this case tests nothing new)
        single = impulse.make_stepper("momentum-gnn", json.dumps(options)).step(scene, t, x, v)[1]
        assert np.abs(x1 - single).max() > 1e-6
    t2, x2, v2 = torch_stepper.step(t, x, v)
    x_m = problem.momentum_step(t, x, v)
    assert np.abs(x_m - (x + 0.01 * v + 1e-4 * np.array([0, -9.81, 0]))).max() > 1e-4, "contact acts"
    correction = np.abs(x1 - x_m).max()
    assert correction > (1e-6 if line_search else 1e-4)
    assert np.abs(x1 - x2).max() <= 1e-5 * correction
    assert np.abs(v1 - v2).max() <= 1e-5 * np.abs(v1 - (x_m - x) / 0.01).max()


def test_export_and_reload_round_trip(tmp_path):
    src = str(tmp_path / "src.h5")
    _impulse.write_random_weights(src, "momentum-gnn", "shell", 8, 2, seed=1, scale=1.0)
    net = load_weights(src)
    net.ranges = {"dt": [0.01, 0.01], "edge_length": [0.01, 0.2]}
    net.recipe = {"trained": True, "steps": 3}
    out = str(tmp_path / "out.h5")
    save_weights(out, net)  # validated by the C++ loader
    again = load_weights(out)
    for (n1, p1), (n2, p2) in zip(net.state_dict().items(), again.state_dict().items()):
        assert n1 == n2
        assert np.array_equal(p1.numpy(), p2.numpy()), n1
    assert again.ranges["dt"] == [0.01, 0.01]
    assert again.recipe["steps"] == 3


def one_step(scene, weights, projection):
    """The C++ and the PyTorch step from the scene's start, and their x_m."""
    cpp = impulse.make_stepper("momentum-gnn", json.dumps({"weights": weights, "velocity_projection": projection,
                                                           "line_search": False}))
    problem = impulse.StepProblem.from_scene(scene)
    t, x, v = 0.0, scene.x0, scene.v0
    cpp_step = cpp.step(scene, t, x, v)[1:]
    torch_step = TorchStepper(load_weights(weights), problem, velocity_projection=projection,
                              line_search=False).step(t, x, v)[1:]
    return cpp_step, torch_step, problem.momentum_step(t, x, v)


@pytest.mark.parametrize("volume_ratio,volume_factor", [(True, False), (False, True), (True, True)])
@pytest.mark.parametrize("projection", [True, False])
def test_torch_matches_cpp_with_the_optional_solid_inputs(tmp_path, projection, volume_ratio, volume_factor):
    weights = str(tmp_path / "w.h5")
    _impulse.write_random_weights(weights, "momentum-gnn", "solid", 16, 3, seed=4, scale=0.3,
                                  volume_ratio=volume_ratio, volume_factor=volume_factor)
    net = load_weights(weights)
    assert (net.volume_ratio, net.volume_factor) == (volume_ratio, volume_factor)
    expected = [VOLUME_RATIO] * volume_ratio + [VOLUME_FACTOR] * volume_factor
    assert net.edge_features[3:] == expected
    scene = impulse.load_scene(scene_file(tmp_path, "solid"))
    (x1, v1), (x2, v2), x_m = one_step(scene, weights, projection)
    correction = np.abs(x1 - x_m).max()
    assert correction > 1e-4
    assert np.abs(x1 - x2).max() <= 1e-5 * correction
    assert np.abs(v1 - v2).max() <= 1e-5 * np.abs(v1 - (x_m - scene.x0) / 0.01).max()


def test_the_volume_factor_input_changes_the_step(tmp_path):
    """With the factor's encoder column zeroed the C++ step differs: the stepper
    reads the column (Gmsh's box has r_e between 10^-0.3 and 10^0.15)."""
    weights, zeroed = str(tmp_path / "w.h5"), str(tmp_path / "zeroed.h5")
    _impulse.write_random_weights(weights, "momentum-gnn", "solid", 16, 3, seed=4, scale=0.3, volume_factor=True)
    net = load_weights(weights)
    with torch.no_grad():
        net.edge_encoder.hidden.weight[:, net.edge_features.index(VOLUME_FACTOR)] = 0.0
    save_weights(zeroed, net)
    scene = impulse.load_scene(scene_file(tmp_path, "solid"))
    (x1, _), _, x_m = one_step(scene, weights, False)
    (x0, _), _, _ = one_step(scene, zeroed, False)
    assert np.abs(x1 - x0).max() > 1e-3 * np.abs(x1 - x_m).max()


def test_the_volume_factor_is_the_mesh_regularity_one(tmp_path):
    """geometry.edge_volume_factor (torch, the graph's edges) against the numpy
    impulse.mesh_regularity.edge_volume_factors (the tets' edges), edge for edge."""
    scene = impulse.load_scene(scene_file(tmp_path, "solid"))
    graph = prepare_graph(impulse.StepProblem.from_scene(scene).graph)
    rest = np.asarray(scene.model["rest_positions"])
    tets = graph["tets"].numpy()
    reference = edge_volume_factors(rest, tets)  # sorted by (a, b), as the graph's edges
    factor = geometry.edge_volume_factor(graph).numpy()
    assert factor.shape == reference.shape
    assert np.allclose(factor, reference, rtol=1e-12)
    assert np.ptp(np.log10(factor)) > 0.2, "a Gmsh box's factors spread"


def test_the_volume_ratio_tells_an_inverted_tet_from_an_upright_one(tmp_path):
    """One vertex of a tet mirrored through the opposite face keeps all six edge
    lengths (so every strain input is unchanged) but turns J from 1 to -1."""
    scene = impulse.load_scene(scene_file(tmp_path, "solid"))
    graph = prepare_graph(impulse.StepProblem.from_scene(scene).graph)
    rest = torch.as_tensor(np.asarray(scene.model["rest_positions"]))
    assert torch.allclose(geometry.edge_min_volume_ratio(rest, graph), torch.ones(len(graph["edges"]),
                                                                                         dtype=torch.float64))
    tet = graph["tets"][0]
    a, b, c, d = (rest[i] for i in tet)
    n = torch.cross(b - a, c - a, dim=0)
    n = n / n.norm()
    x = rest.clone()
    x[tet[3]] = d - 2 * torch.dot(d - a, n) * n
    edges_of_tet = [e for e, (p, q) in enumerate(graph["edges"].tolist()) if p in tet.tolist() and q in tet.tolist()]
    strain = geometry.strain(x, graph["edges"], graph["rest_length"])
    assert torch.abs(strain[edges_of_tet]).max() < 1e-12
    J = geometry.signed_tet_volumes(x, graph["tets"][:1]) / graph["tet_rest_volume"][:1]
    assert abs(float(J[0]) + 1.0) < 1e-9
    # The edges' minimum is over all their tets (the mirrored vertex moves others too).
    assert float(geometry.edge_min_volume_ratio(x, graph)[edges_of_tet].max()) <= -1.0 + 1e-9
