"""Growing a trained network wider: init_from a file whose latent size H divides
the configured network's H' = c H (same layers and inputs).

Function-preserving widening by unit duplication (Net2WiderNet, Chen, Goodfellow
and Shlens 2016, "Net2Net: accelerating learning via knowledge transfer", sec. 2.2):
new unit k (of H') is a copy of old unit k mod H, for the latents of the
residual streams R and S as well as for every MLP's hidden units.

- A weight's rows that produce a latent or hidden unit are copied:
  W'[k, :] = W[k mod H, :], and so are biases and LayerNorm gains and biases.
- A weight's columns that read a duplicated vector are split between the c
  copies: W'[r, k] = W[r mod H, k mod H] p[r, k] (r taken mod H only where the
  rows are copied too), with p > 0 and the c copies' p summing to 1 for every
  entry, so that W' u' = W u when u' is u copied c times.
- GELU acts per unit, and LayerNorm over a vector copied c times sees the same
  mean and the same variance (both are averages over the units), so its output
  is the old output copied: every latent of the wide network is the narrow one's, c times, and
  every decoder output (stretch, bend, MeshGraphNets' acceleration) is the same
  up to float rounding (tests/python/test_training.py,
  test_init_from_a_narrower_network_starts_identical).

The split fractions p are random (drawn from U(0.25, 0.75) and normalized over
the copies): with equal halves the two copies of a unit would receive equal
gradients and stay equal forever, and the added width would buy nothing;
unequal splits give them different gradients from the first step on (Net2Net
adds noise for the same reason; the split keeps the function exact instead).
"""
import re

import torch

# Which column blocks of a 2-D weight are latent-sized (read a duplicated
# vector): "L" a latent block of H columns, an int a block of that many raw
# columns (features, geometry inputs) that are not duplicated.
_EDGE_HIDDEN = re.compile(r"^layers\.\d+\.edge\.hidden\.weight$")
_NODE_HIDDEN = re.compile(r"^layers\.\d+\.node\.hidden\.weight$")
_ENCODER_HIDDEN = re.compile(r"^(node|edge)_encoder\.hidden\.weight$")


def latent_size(state):
    """The latent size H of a GraphNet state dict (its node encoder's width)."""
    return state["node_encoder.hidden.weight"].shape[0]


def column_blocks(name, columns, H):
    """The column layout of weight `name` (2-D, `columns` wide) at latent H."""
    if _ENCODER_HIDDEN.match(name):
        return [columns]
    if _EDGE_HIDDEN.match(name):
        return ["L", "L", "L", columns - 3 * H]
    if _NODE_HIDDEN.match(name):
        return ["L", "L"]
    if columns != H:
        raise ValueError(f"width growth: {name} has {columns} columns, expected the latent size {H}")
    return ["L"]  # an output Linear (reads hidden units) or a decoder's first Linear (reads latents)


def duplicated_rows(value, H, c):
    """Rows (or entries, for a vector) of a latent-sized first axis copied c times."""
    return value.repeat(c, *([1] * (value.dim() - 1))) if value.shape[0] == H else value.clone()


def split_fractions(rows, H, c, generator):
    """rows x (c H) positive fractions, the c copies of each column summing to 1."""
    p = 0.25 + 0.5 * torch.rand(rows, c, H, generator=generator, dtype=torch.float64)
    p = p / p.sum(dim=1, keepdim=True)
    return p.reshape(rows, c * H)


def widened_weight(name, value, H, c, generator):
    """A 2-D weight of the narrow network, widened: rows copied, latent columns split."""
    rows = duplicated_rows(value, H, c)
    blocks, start = [], 0
    for block in column_blocks(name, value.shape[1], H):
        width = H if block == "L" else block
        part = rows[:, start:start + width]
        if block == "L":
            part = part.repeat(1, c).double() * split_fractions(part.shape[0], H, c, generator)
        blocks.append(part.to(value.dtype))
        start += width
    return torch.cat(blocks, dim=1)


def widened_state(old, latent, seed=0):
    """The narrow state dict `old` widened to latent size `latent` (a multiple
    of its own). Buffers that do not depend on the latent size (normalization
    statistics) are copied. Names and the other shapes are the caller's to check
    (train.initialize_from)."""
    H = latent_size(old)
    if latent % H:
        raise ValueError(f"width growth: the latent size {latent} is not a multiple of the file's {H}")
    c = latent // H
    generator = torch.Generator().manual_seed(seed)
    out = {}
    for name, value in old.items():
        if value.dim() == 2:
            wide = widened_weight(name, value, H, c, generator)
        elif name.endswith(("_mean", "_std")):
            wide = value.clone()
        else:
            wide = duplicated_rows(value, H, c)
        out[name] = wide
    return out
