"""Differentiable geometry in float64 torch, mirroring sim/dihedral_angle.hpp and
neural/features.cpp: edge strains, dihedral angles and their closed-form gradients."""
import math
import warnings

import torch

DEGENERATE_HINGE = 1e-10


def edge_vectors(x, edges):
    """x_a - x_b for every undirected edge (a, b): (E, 3)."""
    return x[edges[:, 0]] - x[edges[:, 1]]


def strain(x, edges, rest_length):
    return edge_vectors(x, edges).norm(dim=1) / rest_length - 1.0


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
