#include "neural/momentum_gnn_stepper.hpp"

#include <cstring>

#include "neural/features.hpp"
#include "sim/phase_clock.hpp"

namespace impulse {
namespace {

/// Same shape and the same bits in every entry (so -0 differs from +0 and NaN
/// from nothing equal: equal inputs give the kernels' bitwise-equal outputs).
bool bitwise_equal(const MatrixF& a, const MatrixF& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() &&
         std::memcmp(a.data(), b.data(), sizeof(float) * size_t(a.size())) == 0;
}

}  // namespace

MomentumGnnStepper::MomentumGnnStepper(std::shared_ptr<const NetworkWeights> weights,
                                       NeuralOptions options)
    : NeuralStepper(std::move(weights), options) {
  if (this->weights().kind != NetworkKind::MomentumGnn)
    throw std::invalid_argument("the momentum-gnn stepper needs momentum-gnn weights, got " +
                                to_string(this->weights().kind));
}

void MomentumGnnStepper::bind(const Model& model) {
  const MeshGraph& g = graph();
  network_ = std::make_unique<GraphNetwork>(weights(), g);
  assembly_ = std::make_unique<ImpulseAssembly>(g);
  edge_features_ = std::make_unique<MomentumGnnEdgeFeatures>(g, weights());
  rest_input_test_ = std::make_unique<RestInputTest>(g, weights());
  node_features_.resize(0, 0);  // a new model: its node features are computed again
  const Eigen::VectorXd& m = masses();
  edge_mass_.resize(g.edges.size());
  for (size_t e = 0; e < g.edges.size(); ++e) edge_mass_[e] = 0.5 * (m[g.edges[e][0]] + m[g.edges[e][1]]);
  rest_stretch_.clear();  // a new model: the rest anchors are computed again
  rest_bend_.clear();
  hinge_mass_.resize(g.hinges.size());
  for (size_t h = 0; h < g.hinges.size(); ++h) {
    double s = 0;
    for (int v : g.hinges[h]) s += m[v];
    hinge_mass_[h] = 0.25 * s;
  }
}

void MomentumGnnStepper::predict(const Model& model, const State& start,
                                 const std::vector<char>& pinned, Positions* x) {
  const NetworkWeights& w = weights();
  const MeshGraph& g = graph();
  NeuralPhaseTimes* t = times();
  network_->set_times(t);
  const MatrixF& node_features = node_features_for(model, pinned);
  if (w.rest_anchored) update_rest_anchors(model, pinned, node_features);
  // The first layer's inputs at x_m: strain_, dihedral_, volume_ratio_ (where
  // the pass may be skipped, the hinges' gradients only once the network runs:
  // a skipped pass never moves).
  const bool may_skip = w.rest_anchored && options().skip_at_rest;
  if (may_skip && inputs_certainly_at_rest(*x, start.x)) {
    flops_ = 0;  // every layer's output would be its rest output: zero impulses, x stays x_m
    skipped_network_ = true;
    return;
  }
  layer_geometry(*x, !may_skip);
  {
    PhaseClock clock(&t->features_ms);
    edge_geometry(g, start.x, &start_strain_, nullptr);
    edge_features_->fill(strain_, start_strain_, dihedral_, volume_ratio_, &edge_features_at_x_m_);
  }
  const MatrixF& edge_features = edge_features_at_x_m_;
  if (may_skip && bitwise_equal(edge_features, edge_features_->rest()) && bitwise_equal(geometry_, rest_geometry_)) {
    flops_ = 0;  // every layer's output would be its rest output: zero impulses, x stays x_m
    skipped_network_ = true;
    return;
  }
  if (may_skip && w.body == NetworkBody::Shell) {
    PhaseClock clock(&t->features_ms);
    hinge_geometry(g, *x, &dihedral_, &hinge_gradient_);  // the first move's d theta / dx at x_m
  }
  network_->reset_flops();
  network_->encode(node_features, edge_features);
  double decoder_flops = 0;
  for (int l = 0; l < w.layer_count(); ++l) {
    PhaseClock layer_clock(&t->layer_ms[l]);
    if (l > 0) layer_geometry(*x, true);
    decoder_flops += process_and_decode(l, w.rest_anchored, t);
    move(model, pinned, x);
  }
  flops_ = network_->flops() + decoder_flops;
}

bool MomentumGnnStepper::inputs_certainly_at_rest(const Positions& x_m, const Positions& x_start) {
  PhaseClock clock(&times()->features_ms);
  return rest_input_test_->holds(x_m, x_start);
}

const MatrixF& MomentumGnnStepper::node_features_for(const Model& model, const std::vector<char>& pinned) {
  if (node_features_.rows() > 0 && node_pinned_ == pinned && node_dt_ == model.dt()) return node_features_;
  PhaseClock clock(&times()->features_ms);
  node_features_ = momentum_gnn_node_features(model, weights(), pinned);
  node_pinned_ = pinned;
  node_dt_ = model.dt();
  return node_features_;
}

void MomentumGnnStepper::update_rest_anchors(const Model& model, const std::vector<char>& pinned,
                                             const MatrixF& node_features) {
  const NetworkWeights& w = weights();
  if (!rest_stretch_.empty() && rest_pinned_ == pinned && rest_dt_ == model.dt()) return;
  PhaseClock clock(&times()->features_ms);  // once per model and pin set: counted as input preparation
  const MeshGraph& g = graph();
  const size_t E = g.edges.size();
  network_->set_times(nullptr);
  network_->encode(node_features, edge_features_->rest());
  fill_geometry(std::vector<double>(E, 0.0), std::vector<double>(E, 0.0), std::vector<double>(E, 1.0));
  rest_geometry_ = geometry_;
  rest_stretch_.assign(w.layer_count(), MatrixF());
  rest_bend_.assign(w.layer_count(), MatrixF());
  for (int l = 0; l < w.layer_count(); ++l) {
    process_and_decode(l, false, nullptr);
    rest_stretch_[l] = w_stretch_;
    rest_bend_[l] = w_bend_;
  }
  rest_pinned_ = pinned;
  rest_dt_ = model.dt();
  network_->set_times(times());
}

void MomentumGnnStepper::layer_geometry(const Positions& x, bool hinge_gradient) {
  // Eq. 20: strain (and dihedral deviation, or volume ratio) at x^(l-1).
  PhaseClock clock(&times()->features_ms);
  const MeshGraph& g = graph();
  edge_geometry(g, x, &strain_, nullptr);
  if (weights().body == NetworkBody::Shell)  // the gradient for move
    hinge_geometry(g, x, &dihedral_, hinge_gradient ? &hinge_gradient_ : nullptr);
  if (weights().reads_volume_ratio()) edge_min_volume_ratio(g, x, &volume_ratio_);
  fill_geometry(strain_, dihedral_, volume_ratio_);
}

void MomentumGnnStepper::fill_geometry(const std::vector<double>& strain, const std::vector<double>& dihedral,
                                       const std::vector<double>& ratio) {
  // Normalized like the momentum-step columns of the edge features.
  const NetworkWeights& w = weights();
  const bool shell = w.body == NetworkBody::Shell;
  const int E = int(graph().edges.size());
  const int vr = w.volume_ratio_column();
  geometry_.resize(2 * E, layer_geometry_inputs(w.kind, w.body, vr >= 0));
  for_each_index(E, [&](size_t e) {
    for (size_t d = 2 * e; d < 2 * e + 2; ++d) {
      geometry_(d, 0) = normalized_edge_feature(w, strain[e], 1);
      if (shell) geometry_(d, 1) = normalized_edge_feature(w, dihedral[e], 3);
      if (vr >= 0) geometry_(d, 1) = normalized_edge_feature(w, ratio[e], vr);
    }
  });
}

// Layer l and its decoders. The stretch head runs inside the network's edge
// pass, on each block's pooled rows while they are in cache (eqs. 15, 17);
// where there are hinges, their pooled rows are kept for the bend head, which
// runs after the pass.
double MomentumGnnStepper::process_and_decode(int l, bool anchored, NeuralPhaseTimes* t) {
  const NetworkLayer& L = weights().layers[l];
  const MeshGraph& g = graph();
  const long E = long(g.edges.size()), H = long(g.hinges.size()), latent = weights().latent;
  const bool bends = weights().body == NetworkBody::Shell && H > 0;
  w_stretch_.resize(E, L.stretch.out());
  if (bends) hinge_pooled_.resize(H, latent);
  network_->process(l, geometry_, [&](long begin, long end, const float* pooled, StageTimes& stages) {
    decode_stretch_rows(l, L, anchored, begin, end, pooled, stages);
    if (bends) keep_hinge_rows(begin, end, pooled, stages);
  });
  double flops = L.stretch.flops(E);
  if (bends) {
    L.bend.apply(hinge_pooled_, &w_bend_, &workspace_, t);
    if (anchored) w_bend_ -= rest_bend_[l];
    flops += L.bend.flops(H);
  }
  return flops;
}

// The stretch head and its rest anchor on undirected edges [begin, end).
void MomentumGnnStepper::decode_stretch_rows(int l, const NetworkLayer& L, bool anchored, long begin, long end,
                                             const float* pooled, StageTimes& stages) {
  L.stretch.apply_rows(pooled, end - begin, w_stretch_.data() + begin * w_stretch_.cols(), &workspace_, stages);
  if (!anchored) return;
  StageTimes::Scope scope(stages, StageTimes::Pointwise);
  w_stretch_.middleRows(begin, end - begin) -= rest_stretch_[l].middleRows(begin, end - begin);
}

// The pooled rows of edges [begin, end) that are hinge edges, into hinge_pooled_.
void MomentumGnnStepper::keep_hinge_rows(long begin, long end, const float* pooled, StageTimes& stages) {
  StageTimes::Scope scope(stages, StageTimes::Gather);
  const long latent = hinge_pooled_.cols();
  const std::vector<int>& edge_hinge = graph().edge_hinge;
  for (long e = begin; e < end; ++e)
    if (const int h = edge_hinge[size_t(e)]; h >= 0)
      std::memcpy(hinge_pooled_.data() + h * latent, pooled + (e - begin) * latent, sizeof(float) * size_t(latent));
}

void MomentumGnnStepper::move(const Model& model, const std::vector<char>& pinned, Positions* x) {
  const MeshGraph& g = graph();
  const bool shell = weights().body == NetworkBody::Shell;
  const int E = int(g.edges.size()), H = int(g.hinges.size());
  PhaseClock clock(&times()->impulse_ms);
  const double dt = model.dt();
  // Impulses in double: w grad l (eqs. 13-16) and w_b grad theta (eq. 18),
  // grad theta at x from layer_geometry.
  edge_impulse_.resize(E, 3);
  for_each_index(E, [&](size_t e) {
    const Vec3 d = (x->row(g.edges[e][0]) - x->row(g.edges[e][1])).transpose();
    const double len = d.norm();
    const double W = double(w_stretch_(e, 0)) * edge_mass_[e] * g.rest_length[e] / dt;
    const Vec3 p = len > 0 ? Vec3(W * d / len) : Vec3::Zero();
    edge_impulse_.row(e) = p.transpose();
  });
  hinge_weight_.resize(shell ? H : 0);
  for_each_index(hinge_weight_.size(), [&](size_t h) {
    const double l0 = g.rest_length[g.hinge_edge[h]];
    hinge_weight_[h] = double(w_bend_(h, 0)) * hinge_mass_[h] * l0 * l0 / dt;
  });
  // x^(l) = x^(l-1) + dt^2 a, a_i = impulse_i / (m_i dt)  (eq. 19); pins stay.
  // Each vertex's impulse is summed and applied in one parallel pass.
  const Eigen::VectorXd& m = masses();
  assembly_->for_each_vertex_sum(edge_impulse_, hinge_weight_, hinge_gradient_,
                                 [&](size_t i, const Eigen::RowVector3d& impulse) {
                                   if (!pinned[i]) x->row(Eigen::Index(i)) += (dt / m[Eigen::Index(i)]) * impulse;
                                 });
}

}  // namespace impulse
