"""Training samples from impulse datasets, with the paper's two noises (sec. 5.1):
a global Gaussian on every vertex (sigma 1e-3 for cloth, 6e-4 for solids) and a
local offset: one random direction for all vertices within a radius (1/4 of the
sheet's or 1/2 of the cuboid's longest edge) of a random centre, each with a
magnitude drawn from U(0, 0.05 L), L the longest edge. (The paper's U(0, 0.05)
is in the units of its unit-sized bodies; impulse's bodies are 0.15-1.2 m, so
the offset is taken relative to the body's size. docs/training.md.)"""
import math

import numpy as np
import torch

import _impulse
from .model import material_columns, prepare_graph


class Trajectory:
    """One dataset trajectory with its C++ step problem and cached graph tensors."""

    def __init__(self, path, record, problem):
        self.path, self.index = path, record["index"]
        self.problem = problem  # StepProblem.all_from_dataset's, one read for the whole file
        self.model = self.problem.model
        self.body = record["body"]
        self.x = [np.asarray(a) for a in record["x"]]
        self.v = [np.asarray(a) for a in record["v"]]
        self.times = list(record["times"])
        self.pins = np.asarray(record["pins"], dtype=int)
        self.graph = prepare_graph(self.problem.graph)
        self.tensors = {"dt": self.model["dt"],
                        "masses": torch.as_tensor(np.asarray(self.model["masses"]), dtype=torch.float64),
                        "materials": material_columns(self.model, "shell" if self.body == "shell" else "solid")}
        self.rest = np.asarray(self.model["rest_positions"])
        extent = self.rest.max(0) - self.rest.min(0)
        self.longest_edge = float(extent.max())
        masses = np.asarray(self.model["masses"])
        self.mean_edge_length = lbar = float(np.mean(self.graph["rest_length"].numpy()))
        # Loss scale: sum m lbar^2 / dt^2 makes per-sample potentials comparable.
        self.scale = float(masses.sum() * lbar * lbar / self.model["dt"] ** 2)
        self.stiffness_ratio = stiffness_ratio(self.model, lbar)

    def frames(self):
        return len(self.times)

    def on(self, device):
        """Graph and model tensors on `device` (cached)."""
        device = torch.device(device)
        if device.type == "cpu":
            return self.graph, self.tensors
        if getattr(self, "_device", None) != device:
            move = lambda d: {k: (v.to(device) if torch.is_tensor(v) else v) for k, v in d.items()}
            self._moved = (move(self.graph), move(self.tensors))
            self._device = device
        return self._moved


def stiffness_ratio(model, mean_edge_length):
    """(c dt / lbar)^2 with c^2 = E / rho (the squared speed of sound, mass-weighted
    over the bodies): how much larger the elastic term of the eq. 9 potential is
    than the inertial one for a displacement of one edge length. It is ~0.3-8 on
    solid.h5 and 35-1,800 on solid_fine.h5's millimetre edges (docs/training.md),
    so with the inertial scale alone the stiff samples' losses swamp the others'."""
    bodies = model["bodies"]
    mass = np.array([b["density"] * b["vertex_count"] for b in bodies], dtype=float)
    c2 = np.array([b["youngs_modulus"] / b["density"] for b in bodies], dtype=float)
    return float((mass * c2).sum() / mass.sum() * model["dt"] ** 2 / mean_edge_length ** 2)


def load_trajectories(path):
    d = _impulse.read_dataset(path)
    problems = _impulse.StepProblem.all_from_dataset(path)
    return [Trajectory(path, r, p) for r, p in zip(d["trajectories"], problems)]


def add_noise(x, trajectory, rng, sigma, local_fraction, local_magnitude):
    """x + global Gaussian + local neighbourhood offset; pinned vertices are untouched."""
    y = x + rng.normal(0.0, sigma, size=x.shape)
    centre = x[rng.integers(x.shape[0])]
    radius = local_fraction * trajectory.longest_edge
    direction = rng.normal(size=3)
    direction /= np.linalg.norm(direction)
    near = np.linalg.norm(x - centre, axis=1) < radius
    y[near] += rng.uniform(0.0, local_magnitude * trajectory.longest_edge, size=(near.sum(), 1)) * direction
    if trajectory.pins.size:
        y[trajectory.pins] = x[trajectory.pins]
    return y


def random_rotation(rng):
    q = rng.normal(size=4)
    q /= np.linalg.norm(q)
    w, a, b, c = q
    return np.array([[1 - 2 * (b * b + c * c), 2 * (a * b - c * w), 2 * (a * c + b * w)],
                     [2 * (a * b + c * w), 1 - 2 * (a * a + c * c), 2 * (b * c - a * w)],
                     [2 * (a * c - b * w), 2 * (b * c + a * w), 1 - 2 * (a * a + b * b)]])


def feature_statistics(net, trajectories, samples_per_trajectory=4):
    """Means and standard deviations of the raw input features over training frames."""
    from .model import MeshGraphNet
    nodes, edges = [], []
    for t in trajectories:
        for f in np.linspace(0, t.frames() - 2, samples_per_trajectory).astype(int):
            x, v = t.x[f], t.v[f]
            x_m = torch.as_tensor(t.problem.momentum_step(t.times[f], x, v))
            pinned = torch.as_tensor(t.problem.pinned_mask(t.times[f] + t.model["dt"]))
            if isinstance(net, MeshGraphNet):
                node = net.node_features_raw(t.tensors, pinned, torch.as_tensor(v))
                edge = net.edge_features_raw(t.graph, x_m, torch.as_tensor(t.rest))
            else:
                node = net.node_features_raw(t.tensors, pinned)
                edge = net.edge_features_raw(t.graph, torch.as_tensor(x), x_m)
            nodes.append(node)
            edges.append(edge)
    n, e = torch.cat(nodes), torch.cat(edges)
    return n.mean(0).float(), n.std(0).float(), e.mean(0).float(), e.std(0).float()


def trained_ranges(trajectories):
    """Ranges of the scene quantities the networks check (neural/neural_stepper.cpp)."""
    def span(values):
        return [float(min(values)), float(max(values))]
    lengths = [float(t.graph["rest_length"].min()) for t in trajectories] + \
              [float(t.graph["rest_length"].max()) for t in trajectories]
    bodies = [t.model["bodies"][0] for t in trajectories]
    r = {"edge_length": span(lengths),
         "youngs_modulus": span([b["youngs_modulus"] for b in bodies]),
         "poisson_ratio": span([b["poisson_ratio"] for b in bodies]),
         "density": span([b["density"] for b in bodies]),
         "dt": span([t.model["dt"] for t in trajectories])}
    if trajectories and trajectories[0].body == "shell":
        r["thickness"] = span([b["thickness"] for b in bodies])
    return r
