"""The self-supervised loss: the per-step potential of eq. 9 at the network's
output, Phi(x) = 1/(2 dt^2) ||x - x_m||_M^2 + E_int(x), evaluated by the C++
energies through the bindings (one autograd Function, so physics has one
implementation)."""
import numpy as np
import torch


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


def optimality_gap(phi, phi_ie, phi_momentum):
    """(Phi(x) - Phi(x_IE)) / (Phi(x_m) - Phi(x_IE)): 0 is the IE optimum, 1 no better than x_m."""
    return (phi - phi_ie) / (phi_momentum - phi_ie)
