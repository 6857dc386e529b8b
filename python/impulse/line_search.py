"""The neural steppers' line search along the network's step (line_search, on
by default), for the trainer, the held-out gap and TorchStepper: the C++
NetworkLineSearch through the bindings, so the algorithm has one implementation
(neural/network_line_search.hpp; docs/neural.md, "Line search along the
network's step"):

    x(alpha) = x_m + alpha (x_net - x_m),  alpha* = argmin_{0 <= alpha <= 4} Phi(x(alpha)),

Phi the eq. 9 potential without contact (inertia and internal energy), to
|phi'(alpha)| <= 0.1 |phi'(0)|.
"""
import _impulse

_searchers = {}  # (id(problem), tolerance) -> (problem, its NetworkLineSearch): one layout per problem

STEPPER_SLOPE_TOLERANCE = _impulse.NetworkLineSearch.SLOPE_TOLERANCE


def searched(problem, x_m, x_net, slope_tolerance=STEPPER_SLOPE_TOLERANCE):
    """(the point the line search returns (V, 3) numpy, alpha) for a step of
    `problem` (a StepProblem), from x_m through x_net (numpy, pinned vertices equal in both);
    slope_tolerance: the stopping test |phi'| <= tolerance |phi'(0)| (the
    steppers': 0.1; the loss searches to 1e-3, where its gradient is the
    envelope's)."""
    key = (id(problem), slope_tolerance)
    if key not in _searchers:
        _searchers[key] = (problem, _impulse.NetworkLineSearch(problem, slope_tolerance))
    x, alpha, _ = _searchers[key][1].search(x_m, x_net)
    return x, alpha
