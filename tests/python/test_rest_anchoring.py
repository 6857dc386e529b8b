"""Rest anchoring of MomentumGNN (docs/neural.md, "Rest anchoring"): every
layer's stretch and bend weights are taken relative to the network's own
weights on the undeformed state. Checked here: the C++ stepper and the PyTorch
model agree on anchored weights; an undeformed momentum step gets exactly no
correction (implicit Euler's answer there), where the same weights unanchored
move it; near rest the correction shrinks with the deformation; the C++
stepper recomputes its anchors when the pins change; the flag survives a
save and reload."""
import json

import numpy as np
import pytest

import impulse
from impulse.stepping import TorchStepper
from impulse.weights import load_weights, save_weights
import _impulse


def anchored_random_weights(tmp_path, body, volume_ratio=False, volume_factor=False):
    """(unanchored path, anchored path) of the same random weights."""
    plain = str(tmp_path / f"{body}_plain.h5")
    _impulse.write_random_weights(plain, "momentum-gnn", body, 16, 3, seed=4, scale=0.3, volume_ratio=volume_ratio,
                                  volume_factor=volume_factor)
    net = load_weights(plain)
    net.rest_anchored = True
    anchored = str(tmp_path / f"{body}_anchored.h5")
    save_weights(anchored, net)  # validated by the C++ loader
    return plain, anchored


def scene(tmp_path, body, twist=1.0, pins=None, gravity=(0, -9.81, 0), angular=(0.5, 1.5, -1.0)):
    if body == "solid":
        mesh = {"primitive": "box", "size": [0.2, 0.2, 0.2], "resolution": 0.07}
    else:
        mesh = {"primitive": "sheet", "size": [0.4, 0.4], "resolution": 0.08}
    b = {"type": body, "mesh": mesh,
         "transform": {"rotation": {"axis": [1, 2, 3], "angle_deg": 40}},
         "initial_velocity": {"linear": [0.3, 0.1, -0.2], "angular": list(angular)}}
    if twist:
        b["initial_deformation"] = {"type": "twist", "rate": twist}
    if pins:
        b["pins"] = pins
    s = {"time": {"dt": 0.01, "steps": 3}, "gravity": list(gravity), "bodies": [b]}
    p = tmp_path / f"{body}_{twist}.json"
    p.write_text(json.dumps(s))
    return impulse.load_scene(str(p))


def cpp_stepper(weights, **options):
    return impulse.make_stepper("momentum-gnn", json.dumps({"weights": weights, "line_search": False,
                                                            "velocity_projection": False, **options}))


@pytest.mark.parametrize("body,volume_ratio,volume_factor", [("solid", False, False), ("solid", True, False),
                                                             ("solid", False, True), ("shell", False, False)])
def test_torch_matches_cpp_on_anchored_weights(tmp_path, body, volume_ratio, volume_factor):
    plain, anchored = anchored_random_weights(tmp_path, body, volume_ratio, volume_factor)
    s = scene(tmp_path, body)
    problem = impulse.StepProblem.from_scene(s)
    x_m = problem.momentum_step(0.0, s.x0, s.v0)
    x1 = cpp_stepper(anchored).step(s, 0.0, s.x0, s.v0)[1]
    x2 = TorchStepper(load_weights(anchored), problem, velocity_projection=False, line_search=False).step(
        0.0, s.x0, s.v0)[1]
    x_plain = cpp_stepper(plain).step(s, 0.0, s.x0, s.v0)[1]
    correction = np.abs(x1 - x_m).max()
    assert correction > 1e-4, "the anchored network must still correct a deformed state"
    assert np.abs(x1 - x_plain).max() > 1e-3 * correction, "anchoring must change the step"
    # The anchored weights are differences of two float32 outputs: their rounding
    # is that of the unanchored network's, the tolerance of test_parity.py on it.
    assert np.abs(x1 - x2).max() <= 1e-5 * np.abs(x_plain - x_m).max()


@pytest.mark.parametrize("body,volume_factor", [("solid", False), ("solid", True), ("shell", False)])
def test_an_undeformed_momentum_step_gets_no_correction(tmp_path, body, volume_factor):
    """A rotated rest shape translating without gravity: x_start and x_m are
    undeformed, so grad E(x_m) = 0 and implicit Euler returns x_m itself (the
    volume factor, a rest-mesh input, is part of the anchor)."""
    plain, anchored = anchored_random_weights(tmp_path, body, volume_factor=volume_factor)
    s = scene(tmp_path, body, twist=0, gravity=(0, 0, 0), angular=(0, 0, 0))
    x_m = impulse.StepProblem.from_scene(s).momentum_step(0.0, s.x0, s.v0)
    assert np.abs(cpp_stepper(plain).step(s, 0.0, s.x0, s.v0)[1] - x_m).max() > 1e-4, \
        "the unanchored weights move an undeformed state (the bias anchoring removes)"
    for projection in (False, True):
        x = cpp_stepper(anchored, velocity_projection=projection).step(s, 0.0, s.x0, s.v0)[1]
        assert np.abs(x - x_m).max() <= 1e-12


def test_near_rest_the_correction_shrinks_with_the_deformation(tmp_path):
    plain, anchored = anchored_random_weights(tmp_path, "solid")
    corrections = []
    for twist in (0.02, 0.01):
        s = scene(tmp_path, "solid", twist=twist, gravity=(0, 0, 0), angular=(0, 0, 0))
        x_m = impulse.StepProblem.from_scene(s).momentum_step(0.0, s.x0, s.v0)
        corrections.append(np.abs(cpp_stepper(anchored).step(s, 0.0, s.x0, s.v0)[1] - x_m).max())
    assert corrections[1] > 0
    assert 0.4 < corrections[1] / corrections[0] < 0.6  # first order in the deformation


def test_cpp_recomputes_the_anchors_when_the_pins_change(tmp_path):
    _, anchored = anchored_random_weights(tmp_path, "shell")
    pins = [{"box": {"min": [-1, -1, -1], "max": [1, 0.0, 1]}, "release_time": 0.015}]
    s = scene(tmp_path, "shell", pins=pins)
    stepper = cpp_stepper(anchored)
    t, x, v = 0.0, s.x0, s.v0
    for _ in range(2):  # pinned: anchors for the pinned set
        t, x, v = stepper.step(s, t, x, v)
    continued = stepper.step(s, t, x, v)[1]  # t = 0.02: released
    fresh = cpp_stepper(anchored).step(s, t, x, v)[1]
    assert np.abs(continued - fresh).max() <= 1e-12
    torch_x = TorchStepper(load_weights(anchored), impulse.StepProblem.from_scene(s), velocity_projection=False,
                           line_search=False).step(t, x, v)[1]
    assert np.abs(continued - torch_x).max() <= 1e-6  # float32 rounding of the MLPs (m), as in test_parity.py


def test_the_flag_survives_save_and_reload(tmp_path):
    plain, anchored = anchored_random_weights(tmp_path, "shell")
    assert not load_weights(plain).rest_anchored
    net = load_weights(anchored)
    assert net.rest_anchored
    again = str(tmp_path / "again.h5")
    save_weights(again, net)
    assert load_weights(again).rest_anchored


def test_an_undeformed_state_gets_no_correction_in_torch_too(tmp_path):
    _, anchored = anchored_random_weights(tmp_path, "shell")
    s = scene(tmp_path, "shell", twist=0, gravity=(0, 0, 0), angular=(0, 0, 0))
    problem = impulse.StepProblem.from_scene(s)
    x_m = problem.momentum_step(0.0, s.x0, s.v0)
    x = TorchStepper(load_weights(anchored), problem, velocity_projection=False, line_search=False).step(
        0.0, s.x0, s.v0)[1]
    assert np.abs(np.asarray(x) - x_m).max() <= 1e-12


def test_torch_computes_the_anchors_once_per_rollout_and_again_after_a_parameter_change(tmp_path, monkeypatch):
    """TorchStepper (no gradient) reuses the rest pass across steps, as the C++
    stepper does; a changed parameter or node feature gives fresh anchors."""
    _, anchored = anchored_random_weights(tmp_path, "solid")
    s = scene(tmp_path, "solid")
    problem = impulse.StepProblem.from_scene(s)
    net = load_weights(anchored)
    calls = []
    rest_weights = net.rest_weights
    monkeypatch.setattr(net, "rest_weights", lambda *a: calls.append(1) or rest_weights(*a))
    stepper = TorchStepper(net, problem, velocity_projection=False, line_search=False)
    t, x, v = 0.0, s.x0, s.v0
    for _ in range(3):
        t, x, v = stepper.step(t, x, v)
    assert len(calls) == 1
    cached = np.asarray(stepper.step(t, x, v)[1])
    import torch
    with torch.no_grad():
        net.layers[0].edge.hidden.weight.mul_(1.5)  # (a stretch bias would cancel in the anchoring)
    changed = np.asarray(stepper.step(t, x, v)[1])
    assert len(calls) == 2, "a parameter changed in place: the anchors are recomputed"
    fresh = np.asarray(TorchStepper(net, problem, velocity_projection=False, line_search=False).step(t, x, v)[1])
    assert np.abs(changed - cached).max() > 0
    assert np.abs(changed - fresh).max() <= 1e-12
