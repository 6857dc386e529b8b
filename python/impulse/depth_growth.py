"""Growing a trained network deeper: init_from a file with fewer message-passing
layers than the configured network (same latent size and inputs).

The file's layers become the network's first layers; every layer after them
starts as the identity. A layer updates the latents residually (eqs. 2-3,
model.GraphNet.process):

    S <- S + LayerNorm_e(MLP_e(...)),   R <- R + LayerNorm_n(MLP_n(...)),

so with both LayerNorms' gain and bias set to zero it adds nothing, and a
MomentumGNN layer whose stretch (and bend) heads' output Linear is zero adds
no impulse. The grown network therefore starts as exactly the file's network
(tests/python/test_training.py, test_init_from_fewer_layers_starts_identical).
Training moves the new layers off the identity in two stages: at first only
the parameters next to the zeros have a gradient (a MomentumGNN's new heads'
output Linear, whose gradient is the head's hidden activation times the
loss's gradient; a MeshGraphNet's new node LayerNorm gains, the normalized
node update times the loss's gradient); once those are nonzero, after the
first optimizer step, the rest of each new layer has a gradient too. The new
layers' other weights keep their random initialization, so they do not start
alike. This is the zero-initialized residual branch of Goyal et al. 2017
("Accurate, Large Minibatch SGD", sec. 5.1) applied to the added layers.
"""
import re

import torch

LAYER_KEY = re.compile(r"^layers\.(\d+)\.")


def layer_count(state):
    """Number of message-passing layers in a state dict."""
    indices = [int(m.group(1)) for m in map(LAYER_KEY.match, state) if m]
    return max(indices) + 1 if indices else 0


def is_added_layer_key(name, file_layers):
    """True for a parameter of a layer beyond the file's `file_layers` layers."""
    m = LAYER_KEY.match(name)
    return bool(m) and int(m.group(1)) >= file_layers


def make_identity_layers(net, first):
    """Sets layers first.. of `net` to the identity (in place, no gradient)."""
    with torch.no_grad():
        for layer in list(net.layers)[first:]:
            for mlp in (layer.edge, layer.node):
                mlp.norm.weight.zero_()
                mlp.norm.bias.zero_()
            for head in ("stretch", "bend"):
                mlp = getattr(layer, head, None)
                if mlp is not None:
                    mlp.output.weight.zero_()
                    mlp.output.bias.zero_()
