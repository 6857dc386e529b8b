"""Differentiable geometry in float64 torch, mirroring sim/dihedral_angle.hpp and
neural/features.cpp: edge strains, dihedral angles and their closed-form gradients."""
import math
import warnings

import torch

DEGENERATE_HINGE = 1e-10


def edge_vectors(x, edges):
    """x_a - x_b for every undirected edge (a, b): (E, 3). (index_select, whose
    backward is an index_add, rather than x[edges[:, 0]], whose backward is a
    slower accumulating index_put in PyTorch 1.13.)"""
    return x.index_select(0, edges[:, 0]) - x.index_select(0, edges[:, 1])


def row_norm(d):
    """|d_i| per row of (N, 3): sqrt(sum d^2). (torch.norm(dim=1) computes the
    same, but its forward and its backward, which masks zero norms, took a
    seventh of a training iteration in PyTorch 1.13 on CPU; docs/training.md.)"""
    return torch.sqrt((d * d).sum(1))


def strain(x, edges, rest_length):
    """|x_a - x_b| / L - 1 per undirected edge: (E,)."""
    return row_norm(edge_vectors(x, edges)) / rest_length - 1.0


def signed_tet_volumes(x, tets):
    """((x1 - x0) x (x2 - x0)) . (x3 - x0) / 6 per tet: (T,), as neural/mesh_graph.cpp."""
    a, b, c, d = (x[tets[:, k]] for k in range(4))
    return (torch.cross(b - a, c - a, dim=1) * (d - a)).sum(1) / 6.0


def edge_min_volume_ratio(x, graph):
    """Per undirected edge, min over its tets of J = V(x) / V_rest (1 without tets),
    as neural/features.cpp edge_min_volume_ratio: (E,)."""
    J = signed_tet_volumes(x, graph["tets"]) / graph["tet_rest_volume"]
    E = graph["edges"].shape[0]
    out = torch.full((E,), math.inf, dtype=x.dtype, device=x.device)
    pairs = graph["edge_tet"]
    with warnings.catch_warnings():  # torch 1.13 calls scatter_reduce beta; its "amin" is what this needs
        warnings.simplefilter("ignore", UserWarning)
        out = out.scatter_reduce(0, pairs[:, 0], J[pairs[:, 1]], reduce="amin")
    return torch.where(torch.isinf(out), torch.ones_like(out), out)


def edge_volume_factor(graph):
    """Per undirected edge, r_e = (sum of |V_rest| of its tets) / (the mean of its
    two vertices' lumped rest volumes, sum of |V_rest| / 4 over a vertex's
    tets), 1 without tets: (E,), as neural/mesh_graph.cpp edge_volume_factor."""
    volume = graph["tet_rest_volume"].abs()
    ends, pairs = graph["edges"], graph["edge_tet"]
    E, V = ends.shape[0], graph["mean_rest_length"].shape[0]
    lumped = torch.zeros(V, dtype=volume.dtype, device=volume.device)
    lumped = lumped.index_add(0, graph["tets"].reshape(-1), (volume / 4.0).repeat_interleave(4))
    around = torch.zeros(E, dtype=volume.dtype, device=volume.device).index_add(0, pairs[:, 0], volume[pairs[:, 1]])
    has_tets = torch.zeros(E, dtype=torch.bool, device=volume.device).index_fill(0, pairs[:, 0], True)
    mean_lumped = 0.5 * (lumped[ends[:, 0]] + lumped[ends[:, 1]])
    return torch.where(has_tets, around / torch.where(has_tets, mean_lumped, torch.ones_like(around)),
                       torch.ones_like(around))


def _hinge_parts(x, hinges):
    x0, x1, x2, x3 = (x[hinges[:, k]] for k in range(4))
    e = x1 - x0
    nA = torch.cross(e, x2 - x0, dim=1)
    nB = torch.cross(x3 - x0, e, dim=1)
    return x0, x1, x2, x3, e, nA, nB


def degenerate(x, hinges):
    _, _, _, _, e, nA, nB = _hinge_parts(x, hinges)
    e2 = (e * e).sum(1)
    return ~((e2 > 0) & (nA.norm(dim=1) > DEGENERATE_HINGE * e2) & (nB.norm(dim=1) > DEGENERATE_HINGE * e2))


def dihedral_angle(x, hinges, rest_angle=None):
    """Signed dihedral angles (H,); degenerate hinges report their rest angle."""
    _, _, _, _, e, nA, nB = _hinge_parts(x, hinges)
    theta = torch.atan2((torch.cross(nA, nB, dim=1) * e).sum(1) / e.norm(dim=1), (nA * nB).sum(1))
    if rest_angle is not None:
        theta = torch.where(degenerate(x, hinges), rest_angle, theta)
    return theta


def wrap_angle(a):
    """Wraps to (-pi, pi]."""
    return a - 2 * math.pi * torch.ceil((a - math.pi) / (2 * math.pi))


def dihedral_angle_gradient(x, hinges):
    """(H, 4, 3) closed-form gradient [Bridson et al. 2003]; zero for degenerate hinges."""
    x0, _, x2, x3, e, nA, nB = _hinge_parts(x, hinges)
    e2 = (e * e).sum(1, keepdim=True)
    length = e2.sqrt()
    g2 = -length / (nA * nA).sum(1, keepdim=True) * nA
    g3 = -length / (nB * nB).sum(1, keepdim=True) * nB
    a2 = ((x2 - x0) * e).sum(1, keepdim=True) / e2
    a3 = ((x3 - x0) * e).sum(1, keepdim=True) / e2
    g0 = -(1 - a2) * g2 - (1 - a3) * g3
    g1 = -a2 * g2 - a3 * g3
    g = torch.stack([g0, g1, g2, g3], dim=1)
    bad = degenerate(x, hinges)
    return torch.where(bad[:, None, None], torch.zeros_like(g), g)
