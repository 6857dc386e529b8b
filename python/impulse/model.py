"""PyTorch MomentumGNN and MeshGraphNets that mirror the C++ steppers
(neural/*.cpp) exactly: the same features, normalization, MLPs, layer-by-layer
impulses, output scaling and velocity projection. docs/neural.md documents them;
tests/python/test_parity.py checks the two agree to float rounding.

Shapes: V vertices, E undirected edges (directed edge 2e is (a <- b), 2e + 1 is
(b <- a) of edge e = (a, b)), H hinges. Positions and impulses are float64; the
MLPs run in float32.
"""
import math

import torch
from torch import nn

from . import geometry

SOLID, SHELL = "solid", "shell"


def expected_node_features(kind, body):
    f = ["velocity_dt_x", "velocity_dt_y", "velocity_dt_z"] if kind == "mgn" else []
    f += ["pinned", "log10_youngs_modulus", "poisson_ratio", "log10_density"]
    if body == SHELL:
        f.append("log10_thickness")
    return f + ["log10_dt"]


# The optional orientation input of MomentumGNN solids (neural/network_weights.hpp):
# per edge, the smallest volume ratio J = V(x) / V_rest of its tets, at x_m and,
# per layer, at x^(l-1). Edge strains cannot tell a tet from its mirror image.
VOLUME_RATIO = "min_volume_ratio_momentum_step"
# The optional rest-mesh input of MomentumGNN solids (neural/network_weights.hpp
# kEdgeVolumeFactorFeature): per edge, log10 r_e (geometry.edge_volume_factor),
# which sets an edge's stiffness-to-mass ratio apart from E / (rho l_e^2). An
# encoder input only; after VOLUME_RATIO when both are read.
VOLUME_FACTOR = "log10_edge_volume_factor"


def expected_edge_features(kind, body, volume_ratio=False, volume_factor=False):
    if kind == "mgn":
        return ["dx_x", "dx_y", "dx_z", "dx_norm", "rest_dx_x", "rest_dx_y", "rest_dx_z", "rest_dx_norm"]
    f = ["log10_rest_length", "strain_momentum_step", "strain_start"]
    if body == SHELL:
        f += ["dihedral_momentum_step", "rest_dihedral", "is_hinge"]
    if volume_ratio:
        f.append(VOLUME_RATIO)
    if volume_factor:
        f.append(VOLUME_FACTOR)
    return f


class Mlp(nn.Module):
    """Linear -> GELU -> Linear [-> LayerNorm] (paper sec. 5.1)."""

    def __init__(self, n_in, hidden, n_out, norm):
        super().__init__()
        self.hidden = nn.Linear(n_in, hidden)
        self.output = nn.Linear(hidden, n_out)
        self.norm = nn.LayerNorm(n_out, eps=1e-5) if norm else None

    def forward(self, x):
        return self.from_hidden_input(self.hidden(x))

    def from_hidden_input(self, h):
        """The MLP after its first Linear: h = hidden(x) (Linear -> here)."""
        y = self.output(nn.functional.gelu(h))
        return self.norm(y) if self.norm is not None else y


class Layer(nn.Module):
    def __init__(self, kind, body, H, g):
        super().__init__()
        self.edge = Mlp(3 * H + g, H, H, True)
        self.node = Mlp(2 * H, H, H, True)
        if kind == "momentum-gnn":
            self.stretch = Mlp(H, H, 1, False)
            if body == SHELL:
                self.bend = Mlp(H, H, 1, False)


class GraphNet(nn.Module):
    """Common parameters and the encode-process of eqs. 1-3."""

    def __init__(self, kind, body, latent=128, layers=10, volume_ratio=False, volume_factor=False):
        super().__init__()
        for reads, name in ((volume_ratio, VOLUME_RATIO), (volume_factor, VOLUME_FACTOR)):
            if reads and (kind != "momentum-gnn" or body != SOLID):
                raise ValueError(f"only momentum-gnn solid networks can read {name}, not {kind} {body}")
        self.kind, self.body, self.latent = kind, body, latent
        self.volume_ratio, self.volume_factor = volume_ratio, volume_factor
        self.node_features = expected_node_features(kind, body)
        self.edge_features = expected_edge_features(kind, body, volume_ratio, volume_factor)
        n, e = len(self.node_features), len(self.edge_features)
        g = 0 if kind == "mgn" else (2 if body == SHELL else 1) + (1 if volume_ratio else 0)
        self.geometry_inputs = g
        self.node_encoder = Mlp(n, latent, latent, True)
        self.edge_encoder = Mlp(e, latent, latent, True)
        self.layers = nn.ModuleList([Layer(kind, body, latent, g) for _ in range(layers)])
        if kind == "mgn":
            self.decoder = Mlp(latent, latent, 3, False)
        for name in ("node_mean", "node_std", "edge_mean", "edge_std"):
            size = n if name.startswith("node") else e
            self.register_buffer(name, torch.zeros(size) if name.endswith("mean") else torch.ones(size))
        self.ranges = {}
        self.recipe = {}
        self.provenance = {}

    # ---- normalization, as in neural/features.cpp
    @staticmethod
    def _normalize(f, mean, std):
        s = torch.where(std > 0, std, torch.ones_like(std))
        return (f - mean) / s

    def process(self, graph, R, S, l, geometry_f32):
        """One message-passing layer (eqs. 2-3); returns the new (R, S).

        The edge MLP reads [S, R_recv, R_send, g]; its first Linear is applied
        as edge_hidden_input does, projecting the node parts on V rows before
        gathering them to the 2E directed edges (the same function)."""
        layer = self.layers[l]
        recv, send = graph["receiver"], graph["sender"]
        m = layer.edge.from_hidden_input(edge_hidden_input(layer.edge.hidden, S, R, recv, send, geometry_f32))
        S = S + m
        agg = torch.zeros_like(R).index_add_(0, recv, m)
        R = R + layer.node(torch.cat([R, agg], dim=1))
        return R, S


def edge_hidden_input(linear, S, R, recv, send, geometry_f32=None):
    """linear(cat([S, R[recv], R[send], g], 1)) without forming the (2E, 3H + g)
    concatenation: W = [W_S | W_r | W_s | W_g] by input columns, and

        linear(...) = S W_S^T + (R W_r^T)[recv] + (R W_s^T)[send] + g W_g^T + b.

    The node parts are multiplied on V rows and then gathered, instead of
    gathered to 2E rows (about 13 V for tets, 6 V for triangles) and then
    multiplied: a third of the matrix products of the concatenated form, in the
    forward pass and in the backward pass (docs/training.md, "Where an iteration
    goes"). Shapes: S (2E, H), R (V, H), recv/send (2E,), g (2E, k) or None."""
    H = S.shape[1]
    W = linear.weight
    out = torch.addmm(linear.bias, S, W[:, :H].t())
    out = out + (R @ W[:, H:2 * H].t()).index_select(0, recv) + (R @ W[:, 2 * H:3 * H].t()).index_select(0, send)
    if geometry_f32 is not None:
        out = out + geometry_f32 @ W[:, 3 * H:].t()
    return out


def prepare_graph(graph, device="cpu"):
    """Tensors of a C++ mesh graph (StepProblem.graph)."""
    edges = torch.as_tensor(graph["edges"], dtype=torch.long, device=device).reshape(-1, 2)
    E = edges.shape[0]
    receiver = torch.stack([edges[:, 0], edges[:, 1]], dim=1).reshape(-1)
    sender = torch.stack([edges[:, 1], edges[:, 0]], dim=1).reshape(-1)
    hinges = torch.as_tensor(graph["hinges"], dtype=torch.long, device=device).reshape(-1, 4)
    prepared = {
        "edges": edges,
        "receiver": receiver,
        "sender": sender,
        "rest_length": torch.as_tensor(graph["rest_length"], dtype=torch.float64, device=device).reshape(E),
        "hinges": hinges,
        "hinge_edge": torch.as_tensor(graph["hinge_edge"], dtype=torch.long, device=device).reshape(-1),
        "edge_hinge": torch.as_tensor(graph["edge_hinge"], dtype=torch.long, device=device).reshape(E),
        "rest_angle": torch.as_tensor(graph["rest_angle"], dtype=torch.float64, device=device).reshape(-1),
        "mean_rest_length": torch.as_tensor(graph["mean_rest_length"], dtype=torch.float64, device=device),
        "tets": torch.as_tensor(graph["tets"], dtype=torch.long, device=device).reshape(-1, 4),
        "tet_rest_volume": torch.as_tensor(graph["tet_rest_volume"], dtype=torch.float64, device=device).reshape(-1),
        "edge_tet": torch.as_tensor(graph["edge_tet"], dtype=torch.long, device=device).reshape(-1, 2),
    }
    # A rest-mesh constant (the optional VOLUME_FACTOR input): once per graph, not per forward pass.
    prepared["edge_volume_factor"] = geometry.edge_volume_factor(prepared)
    return prepared


def material_columns(model, body, device="cpu"):
    """Per-vertex log10 E, nu, log10 rho, [log10 h], log10 dt (raw), from a model dict."""
    V = model["vertex_count"]
    cols = 5 if body == SHELL else 4
    f = torch.zeros(V, cols, dtype=torch.float64, device=device)
    for b in model["bodies"]:
        s = slice(b["first_vertex"], b["first_vertex"] + b["vertex_count"])
        f[s, 0] = math.log10(b["youngs_modulus"])
        f[s, 1] = b["poisson_ratio"]
        f[s, 2] = math.log10(b["density"])
        if body == SHELL:
            f[s, 3] = math.log10(b["thickness"] if b["kind"] == "shell" else 1.0)
        f[s, cols - 1] = math.log10(model["dt"])
    return f


def per_element(dt, first_vertex):
    """The time step of each element (edge, hinge) from its first vertex's:
    dt itself when it is one number (one sample), else dt[first_vertex] for a
    per-vertex dt (V,) of a joined batch (impulse.batch)."""
    return dt[first_vertex] if torch.is_tensor(dt) else dt


def per_vertex_column(dt):
    """dt broadcastable against (V, 3): a number, or a per-vertex (V,) as (V, 1)."""
    return dt[:, None] if torch.is_tensor(dt) else dt


class MomentumGNN(GraphNet):
    """MomentumGNN (paper sec. 4): per layer, a stretch (and, for shells, a
    bend) impulse weight per edge from the latents, applied as impulses along
    the edges (and along the dihedral gradients).

    `rest_anchored` (docs/neural.md, "Rest anchoring"): every layer's weights
    are taken relative to the same network's weights on the undeformed state,

        w_l(x) - w_l(rest),

    where "rest" is the sample's own graph with every deformation input at its
    rest value (strains 0, dihedral deviation 0, volume ratio 1; rest lengths,
    rest angles, pins and materials as they are). An undeformed x_m and x_start
    then get exactly zero impulse, which is implicit Euler's answer there
    (grad E(x_m) = 0, so x_IE = x_m), instead of the network's bias at zero
    strain; near it the output shrinks with the deformation. The rest weights
    depend only on topology, rest shape, pins, materials and dt: the C++
    stepper computes them once per model."""

    def __init__(self, body, latent=128, layers=10, volume_ratio=False, rest_anchored=False, volume_factor=False):
        super().__init__("momentum-gnn", body, latent, layers, volume_ratio, volume_factor)
        self.rest_anchored = rest_anchored

    def edge_features_raw(self, graph, x_start, x_m):
        shell = self.body == SHELL
        sm = geometry.strain(x_m, graph["edges"], graph["rest_length"])
        sn = geometry.strain(x_start, graph["edges"], graph["rest_length"])
        dev = self._hinge_columns(graph, x_m)[0] if shell else None
        ratio = geometry.edge_min_volume_ratio(x_m, graph) if self.volume_ratio else None
        return self._edge_features_from(graph, sm, sn, dev, ratio)

    def rest_edge_features_raw(self, graph):
        """(2E, e) float64: the edge features of the undeformed state (strains 0,
        dihedral deviation 0, volume ratio 1; the volume factor as it is), the
        input of `rest_weights`."""
        zero = torch.zeros(graph["edges"].shape[0], dtype=torch.float64, device=graph["rest_length"].device)
        return self._edge_features_from(graph, zero, zero, zero, torch.ones_like(zero))

    def _edge_features_from(self, graph, strain_m, strain_start, dihedral, ratio):
        """(2E, e) float64 edge features from their raw deformation columns (E,)
        each; dihedral and ratio are read only where the network has those
        columns; the volume factor, a rest-mesh constant, from the prepared graph (as
        neural/features.cpp momentum_gnn_edge_features_from)."""
        cols = [torch.log10(graph["rest_length"]), strain_m, strain_start]
        if self.body == SHELL:
            rest, is_hinge = self._hinge_rest_columns(graph)
            cols += [dihedral, rest, is_hinge]
        if self.volume_ratio:
            cols.append(ratio)
        if self.volume_factor:
            cols.append(torch.log10(graph["edge_volume_factor"]))
        f = torch.stack(cols, dim=1)
        return f.repeat_interleave(2, dim=0)  # both directions of an edge are equal

    def _hinge_columns(self, graph, x):
        """(E,) each: the dihedral deviation at x, the rest angle and is_hinge
        (0 on boundary edges)."""
        rest, is_hinge = self._hinge_rest_columns(graph)
        dev = torch.zeros_like(rest)
        if graph["hinges"].shape[0]:
            theta = geometry.dihedral_angle(x, graph["hinges"], graph["rest_angle"])
            dev = dev.index_put((graph["hinge_edge"],), geometry.wrap_angle(theta - graph["rest_angle"]))
        return dev, rest, is_hinge

    @staticmethod
    def _hinge_rest_columns(graph):
        """(E,) each: the rest angle and is_hinge, which depend on the graph only."""
        E = graph["edges"].shape[0]
        rest = torch.zeros(E, dtype=torch.float64, device=graph["rest_length"].device)
        is_hinge = torch.zeros_like(rest)
        if graph["hinges"].shape[0]:
            he = graph["hinge_edge"]
            rest = rest.index_put((he,), graph["rest_angle"])
            is_hinge = is_hinge.index_put((he,), torch.ones_like(graph["rest_angle"]))
        return rest, is_hinge

    def node_features_raw(self, model_tensors, pinned):
        """(V, 1 + c) float64: pinned, then the material columns."""
        return torch.cat([pinned.to(torch.float64)[:, None], model_tensors["materials"]], dim=1)

    def forward(self, graph, model_tensors, x_start, x_m, pinned):
        """End-of-step positions (V, 3) float64 from the momentum step x_m.

        model_tensors: dict with masses (V,), materials (V, c) raw, dt (float, or
        (V,) per vertex for a joined batch, impulse.batch).
        pinned: (V,) bool. Differentiable with respect to the parameters.
        """
        dt = model_tensors["dt"]
        masses = model_tensors["masses"]
        node = self._normalize(self.node_features_raw(model_tensors, pinned).float(), self.node_mean, self.node_std)
        edge = self._normalize(self.edge_features_raw(graph, x_start, x_m).float(), self.edge_mean, self.edge_std)
        rest_stretch, rest_bend = self.cached_rest_weights(graph, node) if self.rest_anchored else (None, None)
        R, S = self.node_encoder(node), self.edge_encoder(edge)
        edges, E = graph["edges"], graph["edges"].shape[0]
        shell = self.body == SHELL
        edge_mass = 0.5 * (masses[edges[:, 0]] + masses[edges[:, 1]])
        hinges = graph["hinges"]
        hinge_mass = masses[hinges].mean(dim=1) if hinges.shape[0] else None
        edge_dt = per_element(dt, edges[:, 0])
        hinge_dt = per_element(dt, hinges[:, 0]) if hinges.shape[0] else None
        free = (~pinned).to(torch.float64)[:, None]
        x = x_m
        for l, layer in enumerate(self.layers):
            d = geometry.edge_vectors(x, edges)
            length = geometry.row_norm(d)
            geom = self._layer_geometry(length / graph["rest_length"] - 1.0,  # eq. 20 at x^(l-1)
                                        self._hinge_columns(graph, x)[0] if shell else None,
                                        geometry.edge_min_volume_ratio(x, graph) if self.volume_ratio else None)
            R, S = self.process(graph, R, S, l, geom)
            pooled = torch.maximum(S[0::2], S[1::2])
            w_net = layer.stretch(pooled)[:, 0]
            if rest_stretch is not None:
                w_net = w_net - rest_stretch[l]
            w = w_net.double() * edge_mass * graph["rest_length"] / edge_dt
            p = (w / length)[:, None] * d
            impulse = torch.zeros_like(x).index_add(0, edges[:, 0], p).index_add(0, edges[:, 1], -p)
            if shell and hinges.shape[0]:
                wb = layer.bend(pooled[graph["hinge_edge"]])[:, 0]
                if rest_bend is not None:
                    wb = wb - rest_bend[l]
                wb = wb.double()
                l0 = graph["rest_length"][graph["hinge_edge"]]
                wb = wb * hinge_mass * l0 * l0 / hinge_dt
                grad = geometry.dihedral_angle_gradient(x, hinges)  # (H, 4, 3)
                contrib = (wb[:, None, None] * grad).reshape(-1, 3)
                impulse = impulse.index_add(0, hinges.reshape(-1), contrib)
            x = x + free * (per_vertex_column(dt) / masses[:, None]) * impulse
        return x

    def _layer_geometry(self, strain, dihedral, ratio):
        """(2E, g) float32: eq. 20's per-layer inputs from raw per-edge strain,
        [dihedral deviation], [volume ratio], each normalized like its
        momentum-step column (as the C++ fill_geometry)."""
        g = [self._normalized_column(strain, 1)]
        if self.body == SHELL:
            g.append(self._normalized_column(dihedral, 3))
        if self.volume_ratio:
            g.append(self._normalized_column(ratio, self.edge_features.index(VOLUME_RATIO)))
        return torch.stack(g, dim=1).repeat_interleave(2, dim=0)

    def _normalized_column(self, values, column):
        """Raw values of edge feature `column` normalized as that feature (float32)."""
        std = self.edge_std[column] if self.edge_std[column] > 0 else torch.ones_like(self.edge_std[column])
        return (values.float() - self.edge_mean[column]) / std

    def cached_rest_weights(self, graph, node):
        """rest_weights, computed once per graph, node features and parameter
        values while no gradient is recorded (a rollout, as the C++ stepper's
        cache per model, pin set and dt); recomputed on every call in training,
        where the parameters change and the anchors need their gradient."""
        if torch.is_grad_enabled():
            return self.rest_weights(graph, node)
        version = tuple((id(p), p._version) for p in self.parameters())
        cached = getattr(self, "_rest_cache", None)
        if cached is not None and cached[0] is graph and cached[1] == version and torch.equal(cached[2], node):
            return cached[3]
        weights = self.rest_weights(graph, node)
        self._rest_cache = (graph, version, node, weights)
        return weights

    def rest_weights(self, graph, node):
        """Per layer, the stretch weights (E,) and bend weights (H,) or None
        that the network gives the undeformed state (float32, before the
        mass/length/dt scaling): the anchors of `rest_anchored`. node: the
        normalized node features (V, n)."""
        edge = self._normalize(self.rest_edge_features_raw(graph).float(), self.edge_mean, self.edge_std)
        R, S = self.node_encoder(node), self.edge_encoder(edge)
        zero = torch.zeros(graph["edges"].shape[0], dtype=torch.float64, device=edge.device)
        geom = self._layer_geometry(zero, zero, torch.ones_like(zero))
        bend_rows = graph["hinges"].shape[0] > 0 and self.body == SHELL
        stretch, bend = [], []
        for l, layer in enumerate(self.layers):
            R, S = self.process(graph, R, S, l, geom)
            pooled = torch.maximum(S[0::2], S[1::2])
            stretch.append(layer.stretch(pooled)[:, 0])
            bend.append(layer.bend(pooled[graph["hinge_edge"]])[:, 0] if bend_rows else None)
        return stretch, bend


class MeshGraphNet(GraphNet):
    def __init__(self, body, latent=128, layers=10):
        super().__init__("mgn", body, latent, layers)

    @staticmethod
    def node_features_raw(model_tensors, pinned, v_start):
        """(V, 4 + c) float64: v dt, pinned, then the material columns."""
        dt = per_vertex_column(model_tensors["dt"])
        return torch.cat([v_start * dt, pinned.to(torch.float64)[:, None], model_tensors["materials"]], dim=1)

    @staticmethod
    def edge_features_raw(graph, x_m, rest):
        """(2E, 8) float64 per directed edge (receiver <- sender): dx, |dx|, dX, |dX|
        with dx = x_m[sender] - x_m[receiver] and dX the same at rest."""
        recv, send = graph["receiver"], graph["sender"]
        dx = x_m.index_select(0, send) - x_m.index_select(0, recv)
        dX = rest.index_select(0, send) - rest.index_select(0, recv)
        return torch.cat([dx, geometry.row_norm(dx)[:, None], dX, geometry.row_norm(dX)[:, None]], dim=1)

    def forward(self, graph, model_tensors, x_start, x_m, pinned, v_start, rest):
        node = self._normalize(self.node_features_raw(model_tensors, pinned, v_start).float(), self.node_mean,
                               self.node_std)
        edge = self._normalize(self.edge_features_raw(graph, x_m, rest).float(), self.edge_mean, self.edge_std)
        R, S = self.node_encoder(node), self.edge_encoder(edge)
        for l in range(len(self.layers)):
            R, S = self.process(graph, R, S, l, None)
        a = self.decoder(R).double()
        free = (~pinned).to(torch.float64)[:, None]
        return x_m + free * a * graph["mean_rest_length"][:, None]


def project_velocities(masses, x, v, x_m, v_m):
    """Velocity projection (eqs. 21-26) of one body, as neural/velocity_projection.cpp."""
    M = masses.sum()
    c = (masses[:, None] * x).sum(0) / M
    q = x - c
    P_t = (masses[:, None] * v_m).sum(0)
    L_t = torch.cross(x_m, masses[:, None] * v_m, dim=1).sum(0)
    A = torch.zeros(6, 6, dtype=x.dtype)
    eye = torch.eye(3, dtype=x.dtype)
    X = torch.zeros(q.shape[0], 3, 3, dtype=x.dtype)
    X[:, 0, 1], X[:, 0, 2], X[:, 1, 0] = -q[:, 2], q[:, 1], q[:, 2]
    X[:, 1, 2], X[:, 2, 0], X[:, 2, 1] = -q[:, 0], -q[:, 1], q[:, 0]
    m = masses[:, None, None]
    A[:3, :3] = M * eye
    A[:3, 3:] = (m * X.transpose(1, 2)).sum(0)
    A[3:, :3] = (m * X).sum(0)
    A[3:, 3:] = (m * X @ X.transpose(1, 2)).sum(0)
    p = masses[:, None] * v
    r = torch.cat([p.sum(0) - P_t, torch.cross(q, p, dim=1).sum(0) - (L_t - torch.cross(c, P_t, dim=0))])
    lam = torch.linalg.solve(A, r)
    return v - (lam[:3] - torch.cross(q, lam[3:].expand_as(q), dim=1))
