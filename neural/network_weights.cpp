#include "neural/network_weights.hpp"

#include <algorithm>
#include <random>
#include <stdexcept>

namespace impulse {
namespace {

void check_solid_input_allowed(NetworkKind k, NetworkBody b, bool reads, const char* feature) {
  if (reads && (k != NetworkKind::MomentumGnn || b != NetworkBody::Solid))
    throw std::invalid_argument(std::string("only momentum-gnn solid networks can read ") + feature +
                                ", this is a " + to_string(k) + " " + to_string(b) + " network");
}

void check_solid_inputs_allowed(NetworkKind k, NetworkBody b, bool volume_ratio, bool volume_factor) {
  check_solid_input_allowed(k, b, volume_ratio, kVolumeRatioFeature);
  check_solid_input_allowed(k, b, volume_factor, kEdgeVolumeFactorFeature);
}

int column_of(const std::vector<std::string>& features, const char* name) {
  const auto it = std::find(features.begin(), features.end(), name);
  return it == features.end() ? -1 : int(it - features.begin());
}

void check_linear(const Linear& l, int in, int out, const std::string& where) {
  if (l.weight.rows() != out || l.weight.cols() != in)
    throw std::invalid_argument(where + ".weight has shape " + std::to_string(l.weight.rows()) + "x" +
                                std::to_string(l.weight.cols()) + ", expected " +
                                std::to_string(out) + "x" + std::to_string(in));
  if (l.bias.size() != out)
    throw std::invalid_argument(where + ".bias has " + std::to_string(l.bias.size()) +
                                " entries, expected " + std::to_string(out));
  if (!l.weight.allFinite() || !l.bias.allFinite())
    throw std::invalid_argument(where + " has non-finite values");
}

void check_mlp(const Mlp& m, int in, int hidden, int out, bool norm, const std::string& where) {
  check_linear(m.hidden, in, hidden, where + ".hidden");
  check_linear(m.output, hidden, out, where + ".output");
  if (m.has_norm != norm)
    throw std::invalid_argument(where + (norm ? " lacks" : " has") + " a LayerNorm");
  if (norm && (m.norm.gamma.size() != out || m.norm.beta.size() != out))
    throw std::invalid_argument(where + ".norm has the wrong size, expected " + std::to_string(out));
}

Mlp random_mlp(int in, int hidden, int out, bool norm, std::mt19937& rng, double output_scale) {
  auto init = [&](Linear& l, int i, int o, double scale) {
    const float bound = float(scale / std::sqrt(double(i)));
    std::uniform_real_distribution<float> u(-bound, bound);
    l.weight.resize(o, i);
    l.bias.resize(o);
    for (int r = 0; r < o; ++r)
      for (int c = 0; c < i; ++c) l.weight(r, c) = u(rng);
    for (int r = 0; r < o; ++r) l.bias[r] = u(rng);
  };
  Mlp m;
  init(m.hidden, in, hidden, 1.0);
  init(m.output, hidden, out, output_scale);
  m.has_norm = norm;
  if (norm) {
    m.norm.gamma = VectorF::Ones(out);
    m.norm.beta = VectorF::Zero(out);
  }
  return m;
}

}  // namespace

std::string to_string(NetworkKind k) { return k == NetworkKind::MomentumGnn ? "momentum-gnn" : "mgn"; }
std::string to_string(NetworkBody b) { return b == NetworkBody::Solid ? "solid" : "shell"; }

std::vector<std::string> expected_node_features(NetworkKind k, NetworkBody b) {
  std::vector<std::string> f;
  if (k == NetworkKind::MeshGraphNet) f = {"velocity_dt_x", "velocity_dt_y", "velocity_dt_z"};
  f.insert(f.end(), {"pinned", "log10_youngs_modulus", "poisson_ratio", "log10_density"});
  if (b == NetworkBody::Shell) f.push_back("log10_thickness");
  f.push_back("log10_dt");
  return f;
}

int NetworkWeights::volume_ratio_column() const { return column_of(edge_features, kVolumeRatioFeature); }

int NetworkWeights::volume_factor_column() const { return column_of(edge_features, kEdgeVolumeFactorFeature); }

std::vector<std::string> expected_edge_features(NetworkKind k, NetworkBody b, bool volume_ratio, bool volume_factor) {
  if (k == NetworkKind::MeshGraphNet)
    return {"dx_x", "dx_y", "dx_z", "dx_norm", "rest_dx_x", "rest_dx_y", "rest_dx_z", "rest_dx_norm"};
  std::vector<std::string> f = {"log10_rest_length", "strain_momentum_step", "strain_start"};
  if (b == NetworkBody::Shell) f.insert(f.end(), {"dihedral_momentum_step", "rest_dihedral", "is_hinge"});
  if (volume_ratio) f.push_back(kVolumeRatioFeature);
  if (volume_factor) f.push_back(kEdgeVolumeFactorFeature);
  return f;
}

int layer_geometry_inputs(NetworkKind k, NetworkBody b, bool volume_ratio) {
  if (k == NetworkKind::MeshGraphNet) return 0;
  return (b == NetworkBody::Shell ? 2 : 1) + (volume_ratio ? 1 : 0);
}

void validate_layout(const NetworkWeights& w) {
  const bool vr = w.reads_volume_ratio(), vf = w.reads_volume_factor();
  check_solid_inputs_allowed(w.kind, w.body, vr, vf);
  if (w.rest_anchored && w.kind != NetworkKind::MomentumGnn)
    throw std::invalid_argument("rest_anchored: only momentum-gnn networks have per-edge weights to anchor, not " +
                                to_string(w.kind));
  const auto nf = expected_node_features(w.kind, w.body), ef = expected_edge_features(w.kind, w.body, vr, vf);
  auto list = [](const std::vector<std::string>& v) {
    std::string s;
    for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
    return s;
  };
  if (w.node_features != nf)
    throw std::invalid_argument("node features are [" + list(w.node_features) + "], a " +
                                to_string(w.kind) + " " + to_string(w.body) + " network needs [" +
                                list(nf) + "]");
  if (w.edge_features != ef)
    throw std::invalid_argument("edge features are [" + list(w.edge_features) + "], a " +
                                to_string(w.kind) + " " + to_string(w.body) + " network needs [" +
                                list(ef) + "]");
  const int H = w.latent, n = int(nf.size()), e = int(ef.size());
  if (H < 1) throw std::invalid_argument("latent size must be positive");
  if (w.layers.empty()) throw std::invalid_argument("the network has no message-passing layers");
  if (w.node_mean.size() != n || w.node_std.size() != n || w.edge_mean.size() != e ||
      w.edge_std.size() != e)
    throw std::invalid_argument("normalization statistics do not match the feature counts (" +
                                std::to_string(n) + " node, " + std::to_string(e) + " edge)");
  check_mlp(w.node_encoder, n, H, H, true, "encoder.node");
  check_mlp(w.edge_encoder, e, H, H, true, "encoder.edge");
  const int g = layer_geometry_inputs(w.kind, w.body, vr);
  for (int l = 0; l < w.layer_count(); ++l) {
    const std::string p = "layers." + std::to_string(l);
    check_mlp(w.layers[l].edge, 3 * H + g, H, H, true, p + ".edge");
    check_mlp(w.layers[l].node, 2 * H, H, H, true, p + ".node");
    if (w.kind == NetworkKind::MomentumGnn) {
      check_mlp(w.layers[l].stretch, H, H, 1, false, p + ".stretch");
      if (w.body == NetworkBody::Shell) check_mlp(w.layers[l].bend, H, H, 1, false, p + ".bend");
    }
  }
  if (w.kind == NetworkKind::MeshGraphNet) check_mlp(w.decoder, H, H, 3, false, "decoder");
}

NetworkWeights random_weights(NetworkKind k, NetworkBody b, int latent, int layers, unsigned seed,
                              double output_scale, bool volume_ratio, bool volume_factor) {
  std::mt19937 rng(seed);
  NetworkWeights w;
  w.kind = k;
  w.body = b;
  w.latent = latent;
  w.node_features = expected_node_features(k, b);
  w.edge_features = expected_edge_features(k, b, volume_ratio, volume_factor);
  check_solid_inputs_allowed(k, b, volume_ratio, volume_factor);
  const int n = int(w.node_features.size()), e = int(w.edge_features.size()), H = latent;
  w.node_mean = VectorF::Zero(n);
  w.node_std = VectorF::Ones(n);
  w.edge_mean = VectorF::Zero(e);
  w.edge_std = VectorF::Ones(e);
  w.node_encoder = random_mlp(n, H, H, true, rng, 1.0);
  w.edge_encoder = random_mlp(e, H, H, true, rng, 1.0);
  const int g = layer_geometry_inputs(k, b, volume_ratio);
  for (int l = 0; l < layers; ++l) {
    NetworkLayer L;
    L.edge = random_mlp(3 * H + g, H, H, true, rng, 1.0);
    L.node = random_mlp(2 * H, H, H, true, rng, 1.0);
    if (k == NetworkKind::MomentumGnn) {
      L.stretch = random_mlp(H, H, 1, false, rng, output_scale);
      if (b == NetworkBody::Shell) L.bend = random_mlp(H, H, 1, false, rng, output_scale);
    }
    w.layers.push_back(std::move(L));
  }
  if (k == NetworkKind::MeshGraphNet) w.decoder = random_mlp(H, H, 3, false, rng, output_scale);
  const double inf = std::numeric_limits<double>::infinity();
  for (const char* q : {"edge_length", "youngs_modulus", "poisson_ratio", "density", "dt"})
    w.ranges[q] = {-inf, inf};
  if (b == NetworkBody::Shell) w.ranges["thickness"] = {-inf, inf};
  w.recipe = {{"trained", false}, {"init", "uniform(-1/sqrt(in), 1/sqrt(in))"}, {"seed", seed},
              {"output_scale", output_scale}};
  w.provenance = {{"note", "randomly initialized by impulse weights init; not trained"}};
  return w;
}

NetworkWeights with_bf16_products(NetworkWeights w) {
  for (Mlp* m : {&w.node_encoder, &w.edge_encoder, &w.decoder}) m->use_bf16();
  for (NetworkLayer& L : w.layers)
    for (Mlp* m : {&L.edge, &L.node, &L.stretch, &L.bend}) m->use_bf16();
  return w;
}

}  // namespace impulse
