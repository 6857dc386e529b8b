"""A training batch as one disjoint graph: the samples' mesh graphs joined into
one, so that a single network forward and backward serves the whole batch
instead of one per sample (docs/training.md, "Where an iteration goes").

The networks act per vertex, per edge and per hinge, with messages only along
a sample's own edges, so on the joined graph every sample's output is the one
its own graph gives (to float32 rounding of the MLPs' matrix products). Joining
offsets every index by the counts of the samples before it:

| key | shape | indexes | offset by |
|---|---|---|---|
| edges | (E, 2) | vertices | V before |
| receiver, sender | (2E,) | vertices | V before |
| hinges | (H, 4) | vertices | V before |
| hinge_edge | (H,) | edges | E before |
| edge_hinge | (E,) | hinges, -1 for none | H before (where >= 0) |
| tets | (T, 4) | vertices | V before |
| edge_tet | (P, 2) | (edge, tet) pairs | (E, T) before |

Per-element values (rest_length, rest_angle, mean_rest_length,
tet_rest_volume, edge_volume_factor) are concatenated. The model tensors' time step becomes a
per-vertex tensor `dt` (V,), since samples of different datasets may step with
different dt; the networks read it per edge and per hinge at the element's
first vertex (model.per_element).
"""
import torch

VERTEX_INDICES = ("edges", "receiver", "sender", "hinges", "tets")
CONCATENATED = ("rest_length", "rest_angle", "mean_rest_length", "tet_rest_volume", "edge_volume_factor")


def join_graphs(graphs):
    """The disjoint union of prepared graphs (model.prepare_graph's dicts)."""
    joined = {k: [] for k in VERTEX_INDICES + CONCATENATED + ("hinge_edge", "edge_hinge", "edge_tet")}
    v0 = e0 = h0 = t0 = 0
    for g in graphs:
        for k in VERTEX_INDICES:
            joined[k].append(g[k] + v0)
        for k in CONCATENATED:
            joined[k].append(g[k])
        joined["hinge_edge"].append(g["hinge_edge"] + e0)
        joined["edge_hinge"].append(torch.where(g["edge_hinge"] >= 0, g["edge_hinge"] + h0, g["edge_hinge"]))
        joined["edge_tet"].append(g["edge_tet"] + torch.tensor([e0, t0], dtype=g["edge_tet"].dtype, device=g["edge_tet"].device))
        v0 += g["mean_rest_length"].shape[0]
        e0 += g["edges"].shape[0]
        h0 += g["hinges"].shape[0]
        t0 += g["tets"].shape[0]
    return {k: torch.cat(v) for k, v in joined.items()}


def join_model_tensors(tensors):
    """Masses and materials concatenated; dt as a per-vertex tensor (V,)."""
    masses = [t["masses"] for t in tensors]
    return {"masses": torch.cat(masses),
            "materials": torch.cat([t["materials"] for t in tensors]),
            "dt": torch.cat([torch.full_like(m, float(t["dt"])) for m, t in zip(masses, tensors)])}


def split_rows(joined, counts):
    """The per-sample blocks (views) of a joined (V, ...) tensor."""
    return list(torch.split(joined, counts))
