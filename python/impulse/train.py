"""Self-supervised training of MomentumGNN and MeshGraphNets (paper sec. 5.1).

    python3 -m impulse.train --config python/configs/momentum_gnn_solid.json [--resume]
        [--iterations N] [--minutes M] [--device cpu|cuda] [--output DIR]
    torchrun --nproc_per_node=2 -m impulse.train --config ...     # data parallel (gloo on CPU)

Loss: the eq. 9 potential at the network's output, from the C++ energies
(impulse.loss), minus its value at the momentum step and divided by
sum(m) lbar^2 / dt^2 per sample, averaged over the batch. Adam. The paper's two
noises on the start positions; random rotations for MeshGraphNets only.
Checkpoints (atomic) every `checkpoint_every` iterations and --resume; a CSV log
and a loss-curve PNG; validation on held-out trajectories reports the optimality
gap (median, 90th percentile) against the dataset's IE solutions; the weights
file is exported at every validation and at the end, and best_weights.h5 whenever
a validation median is the lowest so far.
"""
import argparse
import csv
import io
import json
import math
import os
import sys
import tempfile
import time

import numpy as np
import torch
import torch.distributed as dist

import _impulse
from . import batch, data, depth_growth, split_dataset, stepping, threads, width_growth
from . import line_search as line_search_module
from .loss import contact_after_network, optimality_gap, searched_step_potential, step_potential
from .model import MeshGraphNet, MomentumGNN
from .weight_average import WeightAverage
from .output_files import exit_on_output_failure, replace_atomically, save_figure
from .weights import save_weights

DEFAULTS = {
    "model": "momentum-gnn", "body": "solid", "latent": 128, "layers": 10,
    "datasets": [], "validation_fraction": 0.1, "batch_size": 8, "learning_rate": 1e-4,
    "iterations": 1000, "seed": 0, "checkpoint_every": 100, "validate_every": 200,
    "validation_samples": 64, "gradient_clip": 1.0,
    "noise": {"sigma": None, "local_fraction": None, "local_magnitude": 0.05, "sigma_per_edge_length": None},
    "rotations": None, "init_from": None, "output": None, "decoder_init_scale": 0.01,
    "loss": "potential", "loss_scale": "inertia", "log_gap_epsilon": 1e-3, "clean_fraction": 0.0, "learning_rate_final": None, "validation_tolerance": 1e-9,
    "dataset_weights": None, "progress_every": 50, "minutes": None,
    "rollout_steps": 0, "rollout_velocity_projection": None, "validation_split": "tail",
    "volume_ratio": False, "volume_factor": False, "warmup_iterations": 0, "loss_after_contact": False,
    "loss_without_contact": False, "weight_average_decay": None, "loss_line_search": False,
    "rest_anchored": False,
}


def load_config(path, overrides):
    with open(path) as f:
        user = json.load(f)
    return complete_config(user, path, overrides)


def complete_config(user, path, overrides=None):
    """A training config from the keys a user gave (`path`: the file they came
    from, for messages and relative dataset paths), with every default filled in."""
    overrides = overrides or {}
    unknown = set(user) - set(DEFAULTS)
    if unknown:
        raise SystemExit(f"{path}: unknown keys {sorted(unknown)} (valid: {sorted(DEFAULTS)})")
    c = json.loads(json.dumps(DEFAULTS))
    for k, v in user.items():
        if k == "noise":
            c["noise"].update(v)
        else:
            c[k] = v
    c.update({k: v for k, v in overrides.items() if v is not None})
    shell = c["body"] == "shell"
    if c["noise"]["sigma"] is None:
        c["noise"]["sigma"] = 1e-3 if shell else 6e-4
    if c["noise"]["local_fraction"] is None:
        c["noise"]["local_fraction"] = 0.25 if shell else 0.5
    if c["rollout_velocity_projection"] is None:  # as the stepper the weights are for: momentum-gnn, mgn
        c["rollout_velocity_projection"] = c["model"] == "momentum-gnn"
    for key in ("volume_ratio", "volume_factor"):
        if c[key] and (c["model"] != "momentum-gnn" or c["body"] != "solid"):
            raise SystemExit(f"{path}: {key}: only momentum-gnn solid networks read it, not {c['model']} {c['body']}")
    if c["rest_anchored"] and c["model"] != "momentum-gnn":
        raise SystemExit(f"{path}: rest_anchored: only momentum-gnn networks have per-edge weights to anchor, not {c['model']}")
    if c["validation_split"] not in ("tail", "per_dataset"):
        raise SystemExit(f"{path}: validation_split must be 'tail' or 'per_dataset', not {c['validation_split']!r}")
    if c["rotations"] is None:
        c["rotations"] = c["model"] == "mgn"
    d = c["weight_average_decay"]
    if d is not None and not (isinstance(d, (int, float)) and 0.0 < d < 1.0):
        raise SystemExit(f"{path}: weight_average_decay: expected a number in (0, 1) or null, got {d!r}")
    base = os.path.dirname(os.path.abspath(path))
    c["datasets"] = [d if os.path.isabs(d) else os.path.normpath(os.path.join(base, d)) for d in c["datasets"]]
    if c["init_from"] and not os.path.isabs(c["init_from"]):
        c["init_from"] = os.path.normpath(os.path.join(base, c["init_from"]))
    if c["output"] is None:
        c["output"] = os.path.join("runs", os.path.splitext(os.path.basename(path))[0])
    if c["loss"] not in ("potential", "log_gap"):
        raise SystemExit(f"{path}: loss: expected 'potential' or 'log_gap', got {c['loss']!r}")
    w = c["loss_line_search"]  # true, false, or the weight of the searched point's loss (the rest: the prediction's)
    if not isinstance(w, bool) and not (isinstance(w, (int, float)) and 0.0 <= w <= 1.0):
        raise SystemExit(f"{path}: loss_line_search: expected true, false or a weight in [0, 1], got {w!r}")
    if c["loss_line_search"] and c["loss_after_contact"]:
        raise SystemExit(f"{path}: loss_line_search: not with loss_after_contact (the steppers search before "
                         "their second contact solve)")
    if c["loss_scale"] not in ("inertia", "inertia_and_stiffness"):
        raise SystemExit(f"{path}: loss_scale: expected 'inertia' or 'inertia_and_stiffness', got {c['loss_scale']!r}")
    if not c["datasets"]:
        raise SystemExit(f"{path}: no datasets")
    w = c["dataset_weights"]
    if w is not None and (not isinstance(w, list) or len(w) != len(c["datasets"])
                          or not all(isinstance(x, (int, float)) and x >= 0 for x in w) or not sum(w) > 0):
        raise SystemExit(f"{path}: dataset_weights: expected {len(c['datasets'])} non-negative numbers "
                         f"(one per dataset) with a positive sum, got {w!r}")
    return c


def make_net(c):
    """A fresh network whose decoders start near zero output (x ~ x_m, gap ~ 1)."""
    if c["model"] == "momentum-gnn":
        net = MomentumGNN(c["body"], c["latent"], c["layers"], c["volume_ratio"], c["rest_anchored"],
                          c["volume_factor"])
    else:
        net = MeshGraphNet(c["body"], c["latent"], c["layers"])
    with torch.no_grad():
        decoders = [net.decoder] if c["model"] == "mgn" else \
            [m for layer in net.layers for m in (layer.stretch, getattr(layer, "bend", None)) if m is not None]
        for d in decoders:
            d.output.weight.mul_(c.get("decoder_init_scale", 0.01))
            d.output.bias.zero_()
    return net


def predict(net, traj, t, x, v, x_m, rotation=None):
    """Network prediction of the end-of-step positions (float64 torch), through the
    trajectory's own graph (not a joined one: the reference the batched trainer is
    tested against)."""
    module = net.module if hasattr(net, "module") else net
    own = traj.on(next(module.parameters()).device)
    return predict_batch(net, [Sample(traj, t, x, v, x_m, rotation)], joined=own)[0]


def initialize_from(net, path, train_set):
    """init_from: the file's parameters. A network that reads inputs the file's
    does not (the volume ratio, appended as the last edge feature and the last
    per-layer geometry input) gets zero weights on them, so it starts as the
    file's network, and their normalization statistics from the training data.
    A network with more layers than the file's gets the file's layers first and
    identity layers after them (depth_growth), again starting as the file's
    network. A network whose latent size is a multiple of the file's gets the
    file's units duplicated (width_growth), again the file's network."""
    from .weights import load_weights
    old = load_weights(path).state_dict()
    state = net.state_dict()
    file_latent, own_latent = width_growth.latent_size(old), width_growth.latent_size(state)
    if file_latent != own_latent:
        try:
            old = width_growth.widened_state(old, own_latent)
        except ValueError as error:
            raise SystemExit(f"init_from {path}: {error}")
    file_layers, own_layers = depth_growth.layer_count(old), depth_growth.layer_count(state)
    if file_layers > own_layers:
        raise SystemExit(f"init_from {path}: it has {file_layers} layers, this network {own_layers}")
    grown = {n for n in state if depth_growth.is_added_layer_key(n, file_layers)}
    if set(old) != set(state) - grown:
        raise SystemExit(f"init_from {path}: its parameters are not this network's "
                         f"(missing {sorted(set(state) - grown - set(old))[:3]}, "
                         f"extra {sorted(set(old) - set(state))[:3]})")
    stats = None
    with torch.no_grad():
        for name, target in state.items():
            if name in grown:
                continue
            value = old[name]
            if value.shape == target.shape:
                target.copy_(value)
            elif value.dim() == 2 and value.shape[0] == target.shape[0] and value.shape[1] < target.shape[1]:
                target.zero_()
                target[:, :value.shape[1]] = value
            elif name in ("edge_mean", "edge_std") and value.shape[0] < target.shape[0]:
                if stats is None:
                    stats = dict(zip(("node_mean", "node_std", "edge_mean", "edge_std"),
                                     data.feature_statistics(net, train_set)))
                target.copy_(stats[name])
                target[:value.shape[0]] = value
            else:
                raise SystemExit(f"init_from {path}: {name} has shape {tuple(value.shape)}, "
                                 f"this network's is {tuple(target.shape)}")
    net.load_state_dict(state)
    depth_growth.make_identity_layers(net, file_layers)


def dataset_groups(c, trajectories):
    """Indices of `trajectories` per dataset of c["datasets"], with each group's
    probability: uniform over trajectories unless c["dataset_weights"] gives one
    weight per dataset (fine-tuning on pinned cloth, paper sec. 5.1, draws mostly
    from that dataset while keeping the others in the mix)."""
    weights = c["dataset_weights"]
    if weights is None:
        return [list(range(len(trajectories)))], [1.0]
    groups = [[i for i, t in enumerate(trajectories) if os.path.abspath(t.path) == d] for d in c["datasets"]]
    pairs = [(g, w) for g, w in zip(groups, weights) if g and w > 0]
    total = sum(w for _, w in pairs)
    return [g for g, _ in pairs], [w / total for _, w in pairs]


def batch_indices(c, iteration, trajectories, world):
    """The whole iteration's samples (same on every rank): (trajectory, frame, noise seed)."""
    rng = np.random.default_rng([c["seed"], iteration])
    groups, probabilities = dataset_groups(c, trajectories)
    out = []
    for k in range(c["batch_size"] * world):
        group = groups[int(rng.choice(len(groups), p=probabilities))] if len(groups) > 1 else groups[0]
        i = group[int(rng.integers(len(group)))]
        f = int(rng.integers(trajectories[i].frames() - 1))
        out.append((i, f, int(rng.integers(2 ** 31))))
    return out


@torch.no_grad()
def own_rollout(net, c, traj, frame, steps):
    """The start state `steps` steps of the network's own rollout after dataset
    frame `frame` ("rollout_steps", pushforward training): a rollout drifts into
    states the reference never visits, and the physics loss needs no reference
    there, so the network learns to correct its own drift. Steps as the
    steppers do, with the line search along the network's step. Falls back to the
    dataset frame when the rollout leaves the finite numbers."""
    t, x, v = traj.times[frame], traj.x[frame], traj.v[frame]
    for _ in range(steps):
        x_m = traj.problem.momentum_step(t, x, v)
        x_next = predict(net, traj, t, x, v, x_m).cpu()
        x_next = stepping.line_searched(traj.problem, x_m, x_next)
        t, x, v = stepping.finish_step(traj.problem, traj.model, traj.tensors["masses"], t, x, v, x_m, x_next,
                                       c["rollout_velocity_projection"])
        if not (np.isfinite(x).all() and np.isfinite(v).all()):
            return traj.times[frame], traj.x[frame], traj.v[frame]
    return t, x, v


def attach_contact_free_problems(trajectories, path):
    """loss_without_contact: each trajectory with a ground gets `free_problem`,
    the StepProblem of its contact-free copy (impulse.split_dataset)."""
    if not any(t.problem.has_contact for t in trajectories):
        return
    with tempfile.TemporaryDirectory() as d:
        copy = os.path.join(d, "split.h5")
        split_dataset.split_dataset(path, copy)
        for traj, free in zip(trajectories, _impulse.StepProblem.all_from_dataset(copy)):
            traj.free_problem = free


def loss_problem(c, traj, x, x_m):
    """The step problem the loss is taken on and the start velocity to pose it
    with. With loss_without_contact, for a trajectory with a ground, eq. 9 about
    the contact-resolved momentum step x_m with the internal energy only: the
    contact-free problem from the velocity whose momentum step is x_m
    (impulse.split_dataset explains why); else the trajectory's own problem."""
    if c["loss_without_contact"] and traj.problem.has_contact:
        return traj.free_problem, split_dataset.velocity_for_momentum_step(x, x_m, traj.model["dt"],
                                                                           traj.model["gravity"])
    return traj.problem, None


class Sample:
    """One training sample, ready for the network: its trajectory, the start
    state (t, x, v) after any own rollout and noise, the momentum step x_m and,
    for MeshGraphNets, the random rotation of its inputs."""

    def __init__(self, traj, t, x, v, x_m, rotation):
        self.traj, self.t, self.x, self.v, self.x_m, self.rotation = traj, t, x, v, x_m, rotation


def noise_sigma(noise, traj):
    """The global noise's standard deviation (m) for a trajectory: `sigma`, or with
    `sigma_per_edge_length` that times the trajectory's mean rest edge length, so
    that bodies meshed 10 times finer get 10 times less noise (the same strain)."""
    if noise["sigma_per_edge_length"] is not None:
        return noise["sigma_per_edge_length"] * traj.mean_edge_length
    return noise["sigma"]


def prepare_sample(net, c, traj, frame, noise_seed):
    """The sample (trajectory, frame, noise seed) of batch_indices, drawn as the
    paper's sec. 5.1 says: own rollout (rollout_steps), noise unless clean, then
    the momentum step and (MeshGraphNets) a rotation, in that order of draws."""
    rng = np.random.default_rng(noise_seed)
    n = c["noise"]
    t, x, v = traj.times[frame], traj.x[frame], traj.v[frame]
    if c["rollout_steps"]:
        t, x, v = own_rollout(net, c, traj, frame, int(rng.integers(c["rollout_steps"] + 1)))
    if rng.uniform() >= c["clean_fraction"]:  # the paper's noises; else the clean (or rolled-out) state
        x = data.add_noise(x, traj, rng, noise_sigma(n, traj), n["local_fraction"], n["local_magnitude"])
    x_m = traj.problem.momentum_step(t, x, v)
    rotation = data.random_rotation(rng) if c["rotations"] else None
    return Sample(traj, t, x, v, x_m, rotation)


def prediction_loss(c, s, x_pred):
    """One sample's loss at the network's prediction x_pred (differentiable in it).

    "potential" (the paper's): (Phi(x_pred) - Phi(x_m)) / scale, the scale
    sum(m) lbar^2 / dt^2, times 1 + (c dt / lbar)^2 with loss_scale
    "inertia_and_stiffness" (data.stiffness_ratio; see loss_scale()).
    "log_gap": log(gap + eps) with gap = (Phi(x_pred) - Phi(x_IE)) / (Phi(x_m) - Phi(x_IE)),
    x_IE the implicit-Euler step from the same (noised) start, solved here. Its
    gradient is still dPhi/dx per sample, weighted by 1 / (Phi(x_pred) - Phi(x_IE) + ...),
    so nearly rigid states, whose Phi(x_m) - Phi(x_IE) is 1e-9 of that of a noised
    one, count as much as noised ones (docs/training.md)."""
    traj, t, x, v = s.traj, s.t, s.x, s.v
    if c["loss_after_contact"] and traj.problem.has_contact:  # what the stepper returns
        x_pred = contact_after_network(x_pred, traj.problem, t, x, v)
    problem, v_loss = loss_problem(c, traj, x, s.x_m)
    if v_loss is not None:
        v = v_loss
    phi_m = problem.potential(t, x, v, s.x_m)
    searched_weight = float(c["loss_line_search"])  # true = 1: all of the loss at the searched point
    phis = []  # (weight, Phi) of the points the loss is taken at
    if searched_weight > 0.0:  # the stepper's output: the line search along the network's step
        phis.append((searched_weight, searched_step_potential(x_pred, problem, t, x, v, s.x_m, traj.problem)))
    if searched_weight < 1.0:  # the network's own prediction
        phis.append((1.0 - searched_weight, step_potential(x_pred, problem, t, x, v)))
    potential_loss = lambda: sum(w * (phi - phi_m) for w, phi in phis) / loss_scale(c, traj)
    if c["loss"] == "potential":
        return potential_loss()
    phi_ie = problem.potential(t, x, v, problem.solve(t, x, v, c["validation_tolerance"])[1])
    span = phi_m - phi_ie
    if not span > 1e-13 * abs(phi_m) + 1e-300:  # the momentum step is already optimal here
        return potential_loss()
    return sum(w * torch.log(torch.clamp(optimality_gap(phi, phi_ie, phi_m), min=0.0) + c["log_gap_epsilon"])
               for w, phi in phis)


def loss_scale(c, traj):
    """What a trajectory's potential difference is divided by. "inertia" (the
    paper's): sum(m) lbar^2 / dt^2, the inertial term of a displacement of one
    mean edge length lbar. "inertia_and_stiffness": that times 1 + (c dt / lbar)^2,
    the elastic term of the same displacement added, so that samples of stiff or
    finely meshed bodies (where the elastic term is up to 1,800x the inertial)
    weigh about as much as soft ones when datasets are mixed."""
    if c["loss_scale"] == "inertia":
        return traj.scale
    return traj.scale * (1.0 + traj.stiffness_ratio)


def sample_loss(net, c, traj, frame, noise_seed):
    """One sample's loss through its own graph (one network pass per sample)."""
    s = prepare_sample(net, c, traj, frame, noise_seed)
    return prediction_loss(c, s, predict(net, s.traj, s.t, s.x, s.v, s.x_m, s.rotation))


def join_samples(samples, device):
    """The joined graph and model tensors of the samples' trajectories (impulse.batch)."""
    on = [s.traj.on(device) for s in samples]
    return batch.join_graphs([g for g, _ in on]), batch.join_model_tensors([m for _, m in on])


def predict_batch(net, samples, joined=None):
    """The network's predictions for several samples in one pass over their
    joined graph (`joined`: the (graph, model tensors) of join_samples, made here
    if not given; or one trajectory's own, for one sample): a list of (V_i, 3)
    float64 tensors, each the one predict() gives for that sample alone, to
    float32 rounding. MeshGraphNets samples with a rotation get rotated inputs
    and their prediction rotated back."""
    module = net.module if hasattr(net, "module") else net
    dev = next(module.parameters()).device
    graph, tensors = joined if joined is not None else join_samples(samples, dev)
    counts = [s.x.shape[0] for s in samples]
    pinned = torch.cat([torch.as_tensor(s.traj.problem.pinned_mask(s.t + s.traj.model["dt"])) for s in samples])
    pinned = pinned.to(dev)
    rotate = lambda a, s: a if s.rotation is None else a @ s.rotation.T  # rotated inputs; rotated back below
    stack = lambda arrays: torch.as_tensor(np.concatenate([rotate(a, s) for a, s in zip(arrays, samples)]), device=dev)
    xs, xm = stack([s.x for s in samples]), stack([s.x_m for s in samples])
    if isinstance(module, MeshGraphNet):
        vs, rest = stack([s.v for s in samples]), stack([s.traj.rest for s in samples])
        out = net(graph, tensors, xs, xm, pinned, vs, rest)
    else:
        out = net(graph, tensors, xs, xm, pinned)
    blocks = batch.split_rows(out, counts)
    return [b if s.rotation is None else b @ torch.as_tensor(s.rotation, device=dev) for b, s in zip(blocks, samples)]


def batch_loss(net, c, samples):
    """The mean loss of (trajectory, frame, noise seed) samples, with one network
    pass over their joined graph; equal to the mean of their sample_loss."""
    prepared = [prepare_sample(net, c, traj, frame, seed) for traj, frame, seed in samples]
    predictions = predict_batch(net, prepared)
    return sum(prediction_loss(c, s, y) for s, y in zip(prepared, predictions)) / len(prepared)


def learning_rate(c, iteration, seconds=None):
    """Cosine decay from learning_rate to learning_rate_final over the run (constant if
    unset), ramped up linearly over the first warmup_iterations. The run is
    c["iterations"] iterations, or, with c["minutes"], that much training time
    (`seconds` so far), so that runs with the same time budget decay alike. The ramp
    matters when fine-tuning: Adam's first steps move every parameter by about the
    learning rate whatever its gradient, which took a trained 10-layer network's
    validation gap from 5.7 to 30 in three steps at 1e-4 (docs/training.md)."""
    lr0, lr1 = c["learning_rate"], c["learning_rate_final"]
    ramp = min(1.0, (iteration + 1) / c["warmup_iterations"]) if c["warmup_iterations"] else 1.0
    if lr1 is None:
        return ramp * lr0
    if c["minutes"] is not None and seconds is not None:
        s = min(1.0, seconds / (60.0 * c["minutes"]))
    else:
        s = min(1.0, iteration / max(1, c["iterations"]))
    return ramp * (lr1 + 0.5 * (lr0 - lr1) * (1.0 + math.cos(math.pi * s)))


class FrameReference:
    """A dataset frame's step problem for the gap and its implicit-Euler optimum:
    t, x, v (the frame), x_m (the momentum step), x_ie (re-solved at `tolerance`),
    phi_m and phi_ie; potential(y) is the potential the gap is taken on (the
    loss's problem, loss_problem, or the trajectory's own without a config)."""

    def __init__(self, c, traj, frame, tolerance):
        self.t, self.x, self.v = traj.times[frame], traj.x[frame], traj.v[frame]
        self.x_m = traj.problem.momentum_step(self.t, self.x, self.v)
        self.problem, v_loss = loss_problem(c, traj, self.x, self.x_m) if c else (traj.problem, None)
        self.v_problem = self.v if v_loss is None else v_loss
        self.phi_m = self.potential(self.x_m)
        self.x_ie = self.problem.solve(self.t, self.x, self.v_problem, tolerance)[1]
        self.phi_ie = self.potential(self.x_ie)

    def potential(self, y):
        return self.problem.potential(self.t, self.x, self.v_problem, y)

    def gap(self, y):
        return optimality_gap(self.potential(y), self.phi_ie, self.phi_m)


@torch.no_grad()
def validation_gaps(net, trajectories, samples, seed=1, tolerance=1e-9, c=None, line_search=False,
                    with_trajectory=False):
    """[(dataset path, optimality gap)] on held-out frames (no noise) against IE steps re-solved at `tolerance`;
    with line_search, the gap of the point the steppers' line search along the
    network's step returns (impulse.line_search); with_trajectory: triples
    (dataset path, gap, trajectory index in its dataset).

    The dataset's next frame is an IE step at the dataset's (looser) tolerance;
    on nearly rigid states Phi(x_m) - Phi(x_IE) is so small that the error of
    that solution would dominate the ratio, so the reference is solved again."""
    rng = np.random.default_rng(seed)
    gaps = []
    for _ in range(samples):
        traj = trajectories[int(rng.integers(len(trajectories)))]
        r = FrameReference(c, traj, int(rng.integers(traj.frames() - 1)), tolerance)
        if not r.phi_m - r.phi_ie > 1e-12 * abs(r.phi_m) + 1e-15:
            continue  # the momentum step is already optimal here
        x_net = predict(net, traj, r.t, r.x, r.v, r.x_m).cpu().numpy()
        if line_search:  # what the stepper returns (before its second contact solve)
            x_net = line_search_module.searched(traj.problem, r.x_m, x_net)[0]
        gap = r.gap(x_net)
        gaps.append((traj.path, gap, traj.index) if with_trajectory else (traj.path, gap))
    return gaps


def gap_summary(gaps):
    """(median, 90th percentile, count) of a list of gaps; NaNs for none."""
    g = np.asarray(gaps, dtype=float)
    return (float(np.median(g)), float(np.percentile(g, 90)), len(g)) if len(g) else (math.nan, math.nan, 0)


def validate(net, trajectories, samples, seed=1, tolerance=1e-9, c=None, per_dataset=None, line_search=False):
    """(median, p90, count) of validation_gaps over all held-out trajectories;
    with a dict `per_dataset`, also fills it with each dataset's summary of the
    same samples (dataset path -> (median, p90, count))."""
    gaps = validation_gaps(net, trajectories, samples, seed, tolerance, c, line_search)
    if per_dataset is not None:
        for path in dict.fromkeys(p for p, _ in gaps):
            per_dataset[path] = gap_summary([g for p, g in gaps if p == path])
    return gap_summary([g for _, g in gaps])


LOSS_LABELS = {"potential": "loss (Phi(x) - Phi(x_m)) / scale",
               "log_gap": "loss log(gap + eps)"}


def plot_log(rows, path, loss_kind="potential"):
    """The run's loss per iteration (its running median) and its validation gaps."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    it = [r["iteration"] for r in rows]
    fig, ax = plt.subplots(1, 2, figsize=(10, 3.5))
    loss = np.array([float(r["loss"]) for r in rows])
    ax[0].plot(it, loss, lw=0.4, alpha=0.5, label="per iteration")
    window = min(100, len(loss))  # running median: single bad batches do not hide the trend
    if window >= 5:
        median = [np.median(loss[max(0, i - window + 1):i + 1]) for i in range(len(loss))]
        ax[0].plot(it, median, lw=1.2, label=f"running median ({window})")
        ax[0].legend(fontsize=8)
    ax[0].set_yscale("symlog", linthresh=1e-2)
    ax[0].set_xlabel("iteration")
    ax[0].set_ylabel(LOSS_LABELS[loss_kind])
    val = [r for r in rows if r["gap_median"] == r["gap_median"] and r["gap_median"] != ""]
    if val:
        ax[1].plot([r["iteration"] for r in val], [r["gap_median"] for r in val], "o-", label="median")
        ax[1].plot([r["iteration"] for r in val], [r["gap_p90"] for r in val], "s--", label="90th percentile")
        ax[1].set_yscale("log")
        ax[1].legend()
    ax[1].set_xlabel("iteration")
    ax[1].set_ylabel("validation optimality gap")
    fig.tight_layout()
    save_figure(fig, path, dpi=100)
    plt.close(fig)


def save_atomic(obj, path):
    """torch.save through PATH.tmp and a rename: a checkpoint is never truncated
    (a fault raises OutputFailed and leaves the previous checkpoint). It is
    serialized in memory first: torch 1.13's file writer aborts the process
    (std::terminate from its destructor) when a write to the file fails."""
    buffer = io.BytesIO()
    torch.save(obj, buffer)

    def write(tmp):
        with open(tmp, "wb") as f:
            f.write(buffer.getbuffer())
    replace_atomically(path, write)


def export(net, c, ranges, out, iteration, gap, name="weights.h5"):
    """OUT/name (weights.h5: the latest validated network; best_weights.h5: the
    one with the lowest validation median so far)."""
    module = net.module if hasattr(net, "module") else net
    module.ranges = ranges
    module.recipe = {"trained": True, "iterations": iteration, "config": c, "loss": "eq. 9 potential",
                     "optimizer": "Adam", "validation_gap_median": gap[0], "validation_gap_p90": gap[1]}
    module.provenance = {"datasets": c["datasets"], "generator": "impulse dataset (ie stepper)",
                         "trainer": "python3 -m impulse.train"}
    save_weights(os.path.join(out, name), module)


def split_held_out(trajectories, fraction, per_dataset=False):
    """(training, held-out): the last `fraction` of the trajectories (of all datasets
    listed, in order; with per_dataset, of each dataset, so that adding a dataset
    to a fine-tuning run keeps the first run's held-out trajectories held out)
    are held out; with one trajectory it is both."""
    if per_dataset:
        paths = list(dict.fromkeys(t.path for t in trajectories))
        parts = [split_held_out([t for t in trajectories if t.path == p], fraction) for p in paths]
        return [t for tr, _ in parts for t in tr], [t for _, va in parts for t in va]
    held_out = max(1, int(round(fraction * len(trajectories)))) if len(trajectories) > 1 else 0
    train_set, val_set = trajectories[: len(trajectories) - held_out], trajectories[len(trajectories) - held_out:]
    return train_set, (val_set or train_set)


def progress_line(rows, start, iterations, minutes=None):
    """'iteration i/N: loss (median of the last 50), s/iteration, time left' for long
    runs; the time left is to the last iteration, or to the `minutes` budget if sooner."""
    recent = [r["loss"] for r in rows[-50:]]
    done_here = len(rows) - start
    per_iteration = (rows[-1]["seconds"] - (rows[start - 1]["seconds"] if start else 0.0)) / max(done_here, 1)
    left = (iterations - rows[-1]["iteration"]) * per_iteration
    if minutes is not None:
        left = min(left, max(0.0, 60.0 * minutes - rows[-1]["seconds"]))
    return (f"iteration {rows[-1]['iteration']}/{iterations}: loss {float(np.median(recent)):.4g} "
            f"(median of the last {len(recent)}), {per_iteration:.2f} s/iteration, about {left / 60:.0f} min left")


def training_seconds(t0, world):
    """Training time so far (t0: time.time() at its start, across resumes), as
    rank 0 measures it, so that every rank takes the same learning rate and
    stops at the same iteration."""
    seconds = time.time() - t0
    if world > 1:
        shared = torch.tensor([seconds], dtype=torch.float64)
        dist.broadcast(shared, 0)
        seconds = float(shared.item())
    return seconds


def out_of_time(c, seconds):
    """Whether `seconds` of training have reached c["minutes"] (None: no limit)."""
    return c["minutes"] is not None and seconds >= 60.0 * c["minutes"]


def average_gradients(net, world):
    """Data parallel: every rank's gradients replaced by their mean over the
    ranks, in one all-reduce of all of them flattened (one call per parameter
    cost a third of a 2-process iteration with gloo; docs/training.md)."""
    params = list(net.parameters())
    for p in params:
        if p.grad is None:
            p.grad = torch.zeros_like(p)
    flat = torch.cat([p.grad.reshape(-1) for p in params])
    dist.all_reduce(flat)
    flat /= world
    offset = 0
    for p in params:
        p.grad.copy_(flat[offset:offset + p.numel()].view_as(p.grad))
        offset += p.numel()


def train(c, resume=False, device="cpu", log=print):
    world = int(os.environ.get("WORLD_SIZE", "1"))
    rank = int(os.environ.get("RANK", "0"))
    if world > 1 and not dist.is_initialized():
        dist.init_process_group("gloo")
    torch.manual_seed(c["seed"])
    os.makedirs(c["output"], exist_ok=True)
    trajectories = []
    for path in c["datasets"]:
        loaded = data.load_trajectories(path)
        if c["loss_without_contact"]:
            attach_contact_free_problems(loaded, path)
        trajectories += loaded
    train_set, val_set = split_held_out(trajectories, c["validation_fraction"],
                                        c["validation_split"] == "per_dataset")
    net = make_net(c)
    if c["init_from"]:
        initialize_from(net, c["init_from"], train_set)
    else:
        stats = data.feature_statistics(net, train_set)
        for name, value in zip(("node_mean", "node_std", "edge_mean", "edge_std"), stats):
            getattr(net, name).copy_(value)
    ranges = data.trained_ranges(train_set)
    net.to(device)
    opt = torch.optim.Adam(net.parameters(), lr=c["learning_rate"])
    start, rows = 0, []
    best_median = math.inf  # the lowest validation median so far (best_weights.h5)
    # With weight_average_decay, validation and export use the average (impulse.weight_average).
    average = WeightAverage(net, c["weight_average_decay"]) if c["weight_average_decay"] else None
    ckpt = os.path.join(c["output"], "checkpoint.pt")
    if resume and os.path.exists(ckpt):
        state = torch.load(ckpt)
        net.load_state_dict(state["net"])
        opt.load_state_dict(state["optimizer"])
        if average is not None:
            average.load_state_dict(state.get("average", state["net"]))
        start, rows = state["iteration"], state["log"]
        best_median = state.get("best_median", math.inf)
        log(f"resumed from {ckpt} at iteration {start}")
    evaluated = average.net if average is not None else net
    # Data parallel: every rank runs its share of the batch; gradients are
    # averaged with an all-reduce (gloo), which is what DistributedDataParallel
    # does, without its one-forward-per-backward restriction.
    model = net
    # "seconds" is training time so far, across resumes.
    t0 = time.time() - (float(rows[-1]["seconds"]) if rows else 0.0)
    gap = (math.nan, math.nan, 0)
    for it in range(start, c["iterations"]):
        samples = batch_indices(c, it, train_set, world)
        mine = samples[rank * c["batch_size"]:(rank + 1) * c["batch_size"]]
        for group in opt.param_groups:
            group["lr"] = learning_rate(c, it, training_seconds(t0, world))
        opt.zero_grad()
        loss = batch_loss(model, c, [(train_set[i], f, s) for i, f, s in mine])
        loss.backward()
        if world > 1:
            average_gradients(net, world)
        if c["gradient_clip"]:
            torch.nn.utils.clip_grad_norm_(net.parameters(), c["gradient_clip"])
        opt.step()
        if average is not None:
            average.update(net)
        value = float(loss)
        if world > 1:
            t = torch.tensor([value])
            dist.all_reduce(t)
            value = float(t) / world
        row = {"iteration": it + 1, "loss": value, "gap_median": "", "gap_p90": "",
               "seconds": training_seconds(t0, world)}
        done = it + 1 == c["iterations"] or out_of_time(c, row["seconds"])
        if rank == 0 and ((it + 1) % c["validate_every"] == 0 or done):
            per_dataset = {}
            gap = validate(evaluated, val_set, c["validation_samples"], tolerance=c["validation_tolerance"], c=c,
                           per_dataset=per_dataset, line_search=bool(c["loss_line_search"]))
            row["gap_median"], row["gap_p90"] = gap[0], gap[1]
            export(evaluated, c, ranges, c["output"], it + 1, gap)
            if gap[0] < best_median:  # NaN (no states) never is
                best_median = gap[0]
                export(evaluated, c, ranges, c["output"], it + 1, gap, name="best_weights.h5")
            log(f"iteration {it + 1}: loss {value:.4g}, validation gap median {gap[0]:.3f}, "
                f"p90 {gap[1]:.3f} ({gap[2]} states), {row['seconds']:.0f} s")
            if len(per_dataset) > 1:
                log("  by dataset: " + "; ".join(f"{os.path.basename(p)} median {m:.3f}, p90 {q:.3f} ({n} states)"
                                                 for p, (m, q, n) in per_dataset.items()))
        rows.append(row)
        if rank == 0 and c["progress_every"] and (it + 1) % c["progress_every"] == 0 and not done:
            log(progress_line(rows, start, c["iterations"], c["minutes"]))
        if rank == 0 and ((it + 1) % c["checkpoint_every"] == 0 or done):
            state = {"net": net.state_dict(), "optimizer": opt.state_dict(), "iteration": it + 1,
                     "log": rows, "config": c, "best_median": best_median}
            if average is not None:
                state["average"] = average.state_dict()
            save_atomic(state, ckpt)
            with open(os.path.join(c["output"], "log.csv"), "w", newline="") as f:
                w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
                w.writeheader()
                w.writerows(rows)
            plot_log(rows, os.path.join(c["output"], "loss.png"), c["loss"])
        if done:
            break
    return evaluated, rows, gap


def main(argv=None):
    p = argparse.ArgumentParser(prog="python3 -m impulse.train", description=__doc__.split("\n\n")[0])
    p.add_argument("--config", required=True)
    p.add_argument("--resume", action="store_true", help="continue from OUTPUT/checkpoint.pt")
    p.add_argument("--iterations", type=int)
    p.add_argument("--output")
    p.add_argument("--minutes", type=float, help="stop (validate, export, checkpoint) after this much training time")
    p.add_argument("--device", default="cpu", help="cpu or cuda")
    a = p.parse_args(argv)
    if a.device.startswith("cuda") and not torch.cuda.is_available():
        raise SystemExit("--device cuda: no CUDA device is available to this PyTorch")
    c = load_config(a.config, {"iterations": a.iterations, "output": a.output, "minutes": a.minutes})
    threads.single_threaded_blas()  # docs/training.md, "Where an iteration goes"
    # Flushed, so a run's log file (nohup, a pipe) shows progress as it happens.
    def run():
        train(c, resume=a.resume, device=a.device, log=lambda line: print(line, flush=True))
        return 0
    return exit_on_output_failure("impulse.train", run)


if __name__ == "__main__":
    sys.exit(main())
