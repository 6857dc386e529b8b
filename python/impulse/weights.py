"""Weights files (docs/file-formats.md, Weights) from and to the PyTorch models.
The layout is the C++ loader's (io/weights_file.cpp); export validates the
file with it."""
import json
import math

import h5py
import numpy as np
import torch

from .model import VOLUME_FACTOR, VOLUME_RATIO, MeshGraphNet, MomentumGNN

from .output_files import replace_atomically

FORMAT, VERSION = "impulse.weights", 1


def _write_mlp(group, mlp):
    group["hidden_weight"] = mlp.hidden.weight.detach().cpu().numpy().astype(np.float32)
    group["hidden_bias"] = mlp.hidden.bias.detach().cpu().numpy().astype(np.float32)
    group["output_weight"] = mlp.output.weight.detach().cpu().numpy().astype(np.float32)
    group["output_bias"] = mlp.output.bias.detach().cpu().numpy().astype(np.float32)
    if mlp.norm is not None:
        group["norm_gamma"] = mlp.norm.weight.detach().cpu().numpy().astype(np.float32)
        group["norm_beta"] = mlp.norm.bias.detach().cpu().numpy().astype(np.float32)


def _read_mlp(group, mlp):
    with torch.no_grad():
        mlp.hidden.weight.copy_(torch.from_numpy(group["hidden_weight"][()]))
        mlp.hidden.bias.copy_(torch.from_numpy(group["hidden_bias"][()]))
        mlp.output.weight.copy_(torch.from_numpy(group["output_weight"][()]))
        mlp.output.bias.copy_(torch.from_numpy(group["output_bias"][()]))
        if mlp.norm is not None:
            mlp.norm.weight.copy_(torch.from_numpy(group["norm_gamma"][()]))
            mlp.norm.bias.copy_(torch.from_numpy(group["norm_beta"][()]))


def _attr(f, name):
    v = f.attrs[name]
    return v.decode() if isinstance(v, bytes) else v


def load_weights(path):
    """A MomentumGNN or MeshGraphNet with the file's parameters."""
    with h5py.File(path, "r") as f:
        if _attr(f, "format") != FORMAT:
            raise ValueError(f"{path}: not an impulse weights file")
        kind, body = _attr(f, "model"), _attr(f, "body")
        latent, layers = int(f.attrs["latent"]), int(f.attrs["layers"])
        if kind == "momentum-gnn":
            rest_anchored = bool(f.attrs.get("rest_anchored", 0))
            edge_features = json.loads(_attr(f, "edge_features"))
            net = MomentumGNN(body, latent, layers, VOLUME_RATIO in edge_features, rest_anchored,
                              VOLUME_FACTOR in edge_features)
        else:
            net = MeshGraphNet(body, latent, layers)
        for name in ("node_mean", "node_std", "edge_mean", "edge_std"):
            getattr(net, name).copy_(torch.from_numpy(f["normalization"][name][()]))
        _read_mlp(f["encoder/node"], net.node_encoder)
        _read_mlp(f["encoder/edge"], net.edge_encoder)
        for l, layer in enumerate(net.layers):
            g = f[f"layers/{l:03d}"]
            _read_mlp(g["edge"], layer.edge)
            _read_mlp(g["node"], layer.node)
            if kind == "momentum-gnn":
                _read_mlp(g["stretch"], layer.stretch)
                if body == "shell":
                    _read_mlp(g["bend"], layer.bend)
        if kind == "mgn":
            _read_mlp(f["decoder"], net.decoder)
        net.ranges = {k: [(-math.inf if v[0] is None else v[0]), (math.inf if v[1] is None else v[1])]
                      for k, v in json.loads(_attr(f, "ranges")).items()}
        net.recipe = json.loads(_attr(f, "recipe"))
        net.provenance = json.loads(_attr(f, "provenance"))
    return net


def save_weights(path, net, validate=True):
    """Writes `net` in the weights format, through PATH.tmp renamed at the end
    (output_files: a fault raises OutputFailed and leaves the previous file);
    with `validate`, reads it back with the C++ loader first."""
    def write(tmp):
        _write_weights(tmp, net)
        if validate:
            import _impulse
            _impulse.validate_weights(str(tmp))
    replace_atomically(path, write)


def _write_weights(path, net):
    with h5py.File(path, "w") as f:
        f.attrs["format"] = FORMAT
        f.attrs["format_version"] = np.int64(VERSION)
        f.attrs["model"] = net.kind
        f.attrs["body"] = net.body
        f.attrs["latent"] = np.int64(net.latent)
        f.attrs["layers"] = np.int64(len(net.layers))
        if getattr(net, "rest_anchored", False):
            f.attrs["rest_anchored"] = np.int64(1)  # docs/file-formats.md; absent = 0
        f.attrs["node_features"] = json.dumps(net.node_features)
        f.attrs["edge_features"] = json.dumps(net.edge_features)
        f.attrs["ranges"] = json.dumps({k: [None if not math.isfinite(v[0]) else v[0],
                                            None if not math.isfinite(v[1]) else v[1]]
                                        for k, v in net.ranges.items()})
        f.attrs["recipe"] = json.dumps(net.recipe)
        f.attrs["provenance"] = json.dumps(net.provenance)
        norm = f.create_group("normalization")
        for name in ("node_mean", "node_std", "edge_mean", "edge_std"):
            norm[name] = getattr(net, name).detach().cpu().numpy().astype(np.float32)
        _write_mlp(f.create_group("encoder/node"), net.node_encoder)
        _write_mlp(f.create_group("encoder/edge"), net.edge_encoder)
        for l, layer in enumerate(net.layers):
            g = f.create_group(f"layers/{l:03d}")
            _write_mlp(g.create_group("edge"), layer.edge)
            _write_mlp(g.create_group("node"), layer.node)
            if net.kind == "momentum-gnn":
                _write_mlp(g.create_group("stretch"), layer.stretch)
                if net.body == "shell":
                    _write_mlp(g.create_group("bend"), layer.bend)
        if net.kind == "mgn":
            _write_mlp(f.create_group("decoder"), net.decoder)
