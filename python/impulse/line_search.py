"""The neural steppers' line search along the network's step (line_search, on
by default), for the trainer, the held-out gap and TorchStepper: the C++
NetworkLineSearch through the bindings, so the algorithm has one implementation
(neural/network_line_search.hpp; docs/neural.md, "Line search along the
network's step"):

    x(alpha) = x_m + alpha (x_net - x_m),  alpha* = argmin_{0 <= alpha <= 4} Phi(x(alpha)),

Phi the eq. 9 potential without contact (inertia and internal energy).
"""
import _impulse

_searchers = {}  # id(problem) -> (problem, its NetworkLineSearch): one layout per problem


def searched(problem, t_end, x_m, x_net):
    """(the point the line search returns (V, 3) numpy, alpha) for a step of
    `problem` (a StepProblem) ending at t_end, from x_m through x_net (numpy)."""
    key = id(problem)
    if key not in _searchers:
        _searchers[key] = (problem, _impulse.NetworkLineSearch(problem))
    x, alpha, _ = _searchers[key][1].search(problem, t_end, x_m, x_net)
    return x, alpha
