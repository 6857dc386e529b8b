"""One step of a PyTorch network on a StepProblem, exactly as the C++ neural
steppers do it (neural/neural_stepper.cpp): momentum step (pins, contact) from
C++, the network and its line search along the network's step (line_search),
with colliders the second contact solve (penalty only) on its
output (repeated with the network contact_iterations times, the contact
displacements fed back spread over k-rings with contact_spread_rings),
finite-difference velocities and the velocity projection of every body
without pins."""
import numpy as np
import torch

import _impulse

from . import line_search
from .model import MeshGraphNet, material_columns, prepare_graph, project_velocities


class TorchStepper:
    def __init__(self, net, problem, velocity_projection=True, device="cpu", contact_after_network=True,
                 contact_iterations=1, contact_spread_rings=0, line_search=True):
        self.net, self.problem, self.vp = net, problem, velocity_projection
        self.line_search = line_search
        self.contact_after_network = contact_after_network
        self.contact_iterations = contact_iterations
        self.spread = contact_spread(problem, contact_spread_rings)
        self.model = problem.model
        self.graph = prepare_graph(problem.graph, device)
        self.tensors = {
            "dt": self.model["dt"],
            "masses": torch.as_tensor(np.asarray(self.model["masses"]), dtype=torch.float64),
            "materials": material_columns(self.model, net.body),
        }
        self.rest = torch.as_tensor(np.asarray(self.model["rest_positions"]), dtype=torch.float64)

    def predict(self, t, x, v, x_m=None):
        """End-of-step positions (torch, differentiable in the parameters)."""
        dt = self.model["dt"]
        if x_m is None:
            x_m = self.problem.momentum_step(t, x, v)
        pinned = torch.as_tensor(self.problem.pinned_mask(t + dt))
        xs, xm = torch.as_tensor(x), torch.as_tensor(x_m)
        if isinstance(self.net, MeshGraphNet):
            return self.net(self.graph, self.tensors, xs, xm, pinned, torch.as_tensor(v), self.rest)
        return self.net(self.graph, self.tensors, xs, xm, pinned)

    def searched(self, t, x_m, x_next):
        """The prediction moved by the steppers' line search (with line_search; torch)."""
        return line_searched(self.problem, x_m, x_next) if self.line_search else x_next

    @torch.no_grad()
    def step(self, t, x, v):
        pinned = self.problem.pinned_mask(t + self.model["dt"])
        x_m = contact_momentum_step(self.problem, self.spread, t, x, v, pinned)
        x_next = self.searched(t, x_m, self.predict(t, x, v, x_m))
        if self.contact_after_network and self.problem.has_contact:
            # Coupled contact (contact_iterations): rerun the network from the
            # momentum step plus the contact displacement so far (spread).
            for _ in range(self.contact_iterations - 1):
                predicted = x_next.numpy()
                displacement = self.problem.contact_after_network(t, x, v, predicted) - predicted
                if not displacement.any():
                    break
                x_m = x_m + joined_displacement(self.spread, displacement, pinned)
                x_next = self.searched(t, x_m, self.predict(t, x, v, x_m))
        return finish_step(self.problem, self.model, self.tensors["masses"], t, x, v, x_m, x_next, self.vp,
                           self.contact_after_network)


def line_searched(problem, x_m, x_next):
    """A network's prediction x_next (torch) moved by the steppers' line search
    along its step from x_m (numpy), as neural/neural_stepper.cpp does; a
    non-finite prediction comes back as it is."""
    return torch.as_tensor(line_search.searched(problem, x_m, x_next.numpy())[0])


def contact_spread(problem, rings):
    """The contact_spread_rings spread of a problem (_impulse.ContactImpulseSpread),
    or None for per-vertex contact (rings 0, or no colliders)."""
    return _impulse.ContactImpulseSpread(problem, rings) if rings > 0 and problem.has_contact else None


def joined_displacement(spread, displacement, pinned):
    """A contact displacement (numpy, V x 3) as it joins the network's target x_m,
    as neural/neural_stepper.cpp: spread over the contact vertices' rings, or per
    vertex without a spread. `pinned`: problem.pinned_mask(t + dt)."""
    return displacement if spread is None else spread.spread(displacement, pinned)


def contact_momentum_step(problem, spread, t, x, v, pinned):
    """x_m with the momentum step's per-vertex contact, its contact displacement
    joined as joined_displacement does (numpy)."""
    x_m = problem.momentum_step(t, x, v)
    if spread is None:
        return x_m
    free = problem.momentum_step(t, x, v, contact=False)
    return free + joined_displacement(spread, x_m - free, pinned)


@torch.no_grad()
def finish_step(problem, model, masses, t, x, v, x_m, x_next, velocity_projection, contact_after_network=True):
    """(t + dt, x_{n+1}, v_{n+1}) from a network's prediction x_next (torch) of the
    step from (t, x, v) with momentum step x_m (numpy), as neural/neural_stepper.cpp:
    the second contact solve, finite-difference velocities, and the velocity
    projection of every body without pins. `model` is problem.model (a dict, cached by the caller)."""
    dt = model["dt"]
    if contact_after_network and problem.has_contact:
        # As the C++ stepper: contact again on the prediction; its
        # displacement is a contact impulse and joins x_m's for the projection.
        predicted = x_next.numpy()
        separated = problem.contact_after_network(t, x, v, predicted)
        x_m = x_m + (separated - predicted)
        x_next = torch.as_tensor(separated)
    xs, xm = torch.as_tensor(x), torch.as_tensor(x_m)
    v_next = (x_next - xs) / dt
    if velocity_projection:
        pinned = problem.pinned_mask(t + dt)
        for b in model["bodies"]:
            s = slice(b["first_vertex"], b["first_vertex"] + b["vertex_count"])
            if any(pinned[s]):
                continue
            v_m = (xm[s] - xs[s]) / dt
            v_next[s] = project_velocities(masses[s], x_next[s], v_next[s], xm[s], v_m)
    return t + dt, x_next.numpy(), v_next.numpy()
