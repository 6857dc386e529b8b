"""The self-supervised loss: the per-step potential of eq. 9 at the network's
output, Phi(x) = 1/(2 dt^2) ||x - x_m||_M^2 + E_int(x), evaluated by the C++
energies through the bindings (one autograd Function, so physics has one
implementation)."""
import numpy as np
import torch

from . import line_search


class StepPotential(torch.autograd.Function):
    """Phi(x_pred) for the step from (t, x, v) of `problem`; dPhi/dx from C++."""

    @staticmethod
    def forward(ctx, x_pred, problem, t, x, v):
        value, grad = problem.potential_and_gradient(t, x, v, x_pred.detach().cpu().numpy().astype(np.float64))
        ctx.save_for_backward(torch.as_tensor(grad, dtype=x_pred.dtype, device=x_pred.device))
        return x_pred.new_tensor(value)

    @staticmethod
    def backward(ctx, g):
        (grad,) = ctx.saved_tensors
        return g * grad, None, None, None, None


def step_potential(x_pred, problem, t, x, v):
    return StepPotential.apply(x_pred, problem, t, x, v)


LOSS_SLOPE_TOLERANCE = 1e-3  # phi'(alpha*) ~ 0, so the gradient below is the envelope's


class SearchedStepPotential(torch.autograd.Function):
    """Phi at the point the steppers' line search along the network's step
    returns, x* = x_m + alpha* (x_pred - x_m) (impulse.line_search; searched on
    `search_problem`'s potential without contact), what the stepper outputs
    ("loss_line_search"). By the envelope theorem its gradient in x_pred is
    alpha* dPhi/dx(x*): phi'(alpha*) = 0 at an interior minimum, and alpha* is
    locally constant at an end of [0, 4]."""

    @staticmethod
    def forward(ctx, x_pred, problem, t, x, v, x_m, search_problem):
        y = x_pred.detach().cpu().numpy().astype(np.float64)
        x_star, alpha = line_search.searched(search_problem, x_m, y, LOSS_SLOPE_TOLERANCE)
        value, grad = problem.potential_and_gradient(t, x, v, x_star)
        ctx.save_for_backward(torch.as_tensor(alpha * grad, dtype=x_pred.dtype, device=x_pred.device))
        return x_pred.new_tensor(value)

    @staticmethod
    def backward(ctx, g):
        (grad,) = ctx.saved_tensors
        return g * grad, None, None, None, None, None, None


def searched_step_potential(x_pred, problem, t, x, v, x_m, search_problem=None):
    """SearchedStepPotential; search_problem (default: problem) is the StepProblem
    whose model the line search uses."""
    return SearchedStepPotential.apply(x_pred, problem, t, x, v, x_m, search_problem or problem)


class ContactAfterNetwork(torch.autograd.Function):
    """The neural steppers' second contact solve (penalty only, per vertex) on a
    prediction y, so that the loss sees what the stepper returns ("loss_after_contact").

    Backward: identity for the vertices the solve leaves where they are; for a
    moved vertex, the projection I - n n^T onto the contact's tangent plane, with
    n the direction it was moved in (the collider's normal). This drops the
    solve's small normal sensitivity (about (m / dt^2) / (m / dt^2 + kappa m), 1 %
    at kappa dt^2 = 100), so a network learns that pushing a vertex into a collider
    costs nothing there and takes momentum out of the body: the only way a
    momentum-conserving network can stop a falling ball (docs/training.md)."""

    @staticmethod
    def forward(ctx, y, problem, t, x, v):
        predicted = y.detach().cpu().numpy().astype(np.float64)
        separated = problem.contact_after_network(t, x, v, predicted)
        d = torch.as_tensor(separated - predicted, dtype=y.dtype, device=y.device)
        length = d.norm(dim=1, keepdim=True)
        moved = (length > 0).to(y.dtype)
        ctx.save_for_backward(d / torch.where(length > 0, length, torch.ones_like(length)) * moved)
        return torch.as_tensor(separated, dtype=y.dtype, device=y.device)

    @staticmethod
    def backward(ctx, g):
        (n,) = ctx.saved_tensors
        return g - n * (n * g).sum(dim=1, keepdim=True), None, None, None, None


def contact_after_network(y, problem, t, x, v):
    return ContactAfterNetwork.apply(y, problem, t, x, v)


def optimality_gap(phi, phi_ie, phi_momentum):
    """(Phi(x) - Phi(x_IE)) / (Phi(x_m) - Phi(x_IE)): 0 is the IE optimum, 1 no better than x_m."""
    return (phi - phi_ie) / (phi_momentum - phi_ie)
