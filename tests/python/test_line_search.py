"""The line search along the network's step through the bindings
(impulse.line_search, the C++ NetworkLineSearch) and the loss through it
("loss_line_search"): where it lands, that it is never worse than the
prediction or the momentum step, and that the loss's gradient is the envelope's."""
import numpy as np
import pytest
import torch

import _impulse
from impulse import line_search
from impulse.loss import optimality_gap, searched_step_potential


@pytest.fixture(scope="module")
def step(make_dataset):
    """(problem, t, x, v, x_m, x_IE, t_end) of a deformed cuboid's step."""
    path = make_dataset("tiny", {"kind": "solid", "trajectories": 1, "seed": 5, "dt": 0.02, "steps": 4,
                                 "record_every": 1, "size_x": [0.1, 0.2], "size_y": [0.1, 0.2],
                                 "size_z": [0.1, 0.2], "resolution": [0.06, 0.08], "ie_tolerance": 1e-8,
                                 "max_speed": 0.5, "max_spin": 2.0})
    p = _impulse.StepProblem.from_dataset(path, 0)
    r = _impulse.read_dataset(path)["trajectories"][0]
    t, v = r["times"][1], np.asarray(r["v"][1])
    x = np.asarray(r["x"][1]) + 2e-3 * np.random.default_rng(0).normal(size=v.shape)  # deformed: work to do
    x_m = p.momentum_step(t, x, v)
    return p, t, x, v, x_m, p.solve(t, x, v, 1e-11)[1], t + p.model["dt"]


def gap(step, y):
    p, t, x, v, x_m, x_ie, _ = step
    return optimality_gap(p.potential(t, x, v, y), p.potential(t, x, v, x_ie), p.potential(t, x, v, x_m))


@pytest.mark.parametrize("scale", [2.0, 0.3])
def test_an_overshoot_or_undershoot_is_moved_to_the_optimum_on_its_ray(step, scale):
    p, _, _, _, x_m, x_ie, t_end = step
    x_net = x_m + scale * (x_ie - x_m)
    y, alpha = line_search.searched(p, x_m, x_net)
    assert alpha * scale == pytest.approx(1.0, abs=0.1)  # the stopping test |phi'| <= 0.1 |phi'(0)|
    assert gap(step, y) < 1e-2 < gap(step, x_net)


def test_an_uphill_prediction_gives_the_momentum_step(step):
    p, _, _, _, x_m, x_ie, t_end = step
    y, alpha = line_search.searched(p, x_m, x_m - (x_ie - x_m))
    assert alpha == 0.0 and np.array_equal(y, x_m)


def test_the_searched_potential_has_the_envelope_gradient(step):
    p, t, x, v, x_m, x_ie, t_end = step
    rng = np.random.default_rng(2)
    y0 = x_m + 1.5 * (x_ie - x_m) + 1e-4 * rng.normal(size=x.shape)
    y = torch.tensor(y0, requires_grad=True)
    searched_step_potential(y, p, t, x, v, x_m).backward()
    grad = y.grad.numpy()
    assert np.abs(grad).max() > 0
    e = rng.normal(size=x.shape)
    h = 1e-6 * np.abs(x_ie - x_m).max() / np.abs(e).max()
    value = lambda z: float(searched_step_potential(torch.tensor(z), p, t, x, v, x_m))
    lp, lm = value(y0 + h * e), value(y0 - h * e)
    assert lp != lm
    assert (lp - lm) / (2 * h) == pytest.approx(float(np.sum(grad * e)), rel=2e-2)
