#include "neural/momentum_gnn_stepper.hpp"

#include "neural/features.hpp"
#include "sim/dihedral_angle.hpp"

namespace impulse {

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
  const Eigen::VectorXd& m = model.masses();
  edge_mass_.resize(g.edges.size());
  for (size_t e = 0; e < g.edges.size(); ++e) edge_mass_[e] = 0.5 * (m[g.edges[e][0]] + m[g.edges[e][1]]);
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
  const bool shell = w.body == NetworkBody::Shell;
  const double dt = model.dt();
  const int E = int(g.edges.size()), H = int(g.hinges.size());
  network_->reset_flops();
  network_->encode(momentum_gnn_node_features(model, w, pinned),
                   momentum_gnn_edge_features(g, w, start.x, *x));
  double decoder_flops = 0;
  const int vr = w.volume_ratio_column();
  auto normalized = [&w](double value, int column) {
    return (float(value) - w.edge_mean[column]) / (w.edge_std[column] > 0 ? w.edge_std[column] : 1.0f);
  };
  for (int l = 0; l < w.layer_count(); ++l) {
    // Eq. 20: strain (and dihedral deviation, or volume ratio) at x^(l-1),
    // normalized like the momentum-step columns of the edge features.
    edge_geometry(g, *x, &strain_, shell ? &dihedral_ : nullptr);
    if (vr >= 0) edge_min_volume_ratio(g, *x, &volume_ratio_);
    geometry_.resize(2 * E, layer_geometry_inputs(w.kind, w.body, vr >= 0));
    for (int e = 0; e < E; ++e)
      for (int d = 2 * e; d < 2 * e + 2; ++d) {
        geometry_(d, 0) = normalized(strain_[e], 1);
        if (shell) geometry_(d, 1) = normalized(dihedral_[e], 3);
        if (vr >= 0) geometry_(d, 1) = normalized(volume_ratio_[e], vr);
      }
    network_->process(l, geometry_);
    network_->pooled_edges(&pooled_);
    const NetworkLayer& L = w.layers[l];
    L.stretch.apply(pooled_, &w_stretch_, &scratch_);
    decoder_flops += L.stretch.flops(E);

    // Impulses in double: w grad l (eqs. 13-16) and w_b grad theta (eq. 18).
    impulse_.setZero(g.nodes, 3);
    for (int e = 0; e < E; ++e) {
      const int a = g.edges[e][0], b = g.edges[e][1];
      const Vec3 d = (x->row(a) - x->row(b)).transpose();
      const double len = d.norm();
      if (!(len > 0)) continue;
      const double W = double(w_stretch_(e, 0)) * edge_mass_[e] * g.rest_length[e] / dt;
      const Vec3 p = W * d / len;
      impulse_.row(a) += p.transpose();
      impulse_.row(b) -= p.transpose();
    }
    if (shell && H > 0) {
      hinge_pooled_.resize(H, w.latent);
      for (int h = 0; h < H; ++h) hinge_pooled_.row(h) = pooled_.row(g.hinge_edge[h]);
      L.bend.apply(hinge_pooled_, &w_bend_, &scratch_);
      decoder_flops += L.bend.flops(H);
      for (int h = 0; h < H; ++h) {
        const auto& v = g.hinges[h];
        const Eigen::Matrix<double, 12, 1> grad = dihedral_angle_gradient<double>(
            x->row(v[0]).transpose(), x->row(v[1]).transpose(), x->row(v[2]).transpose(),
            x->row(v[3]).transpose());
        const double l0 = g.rest_length[g.hinge_edge[h]];
        const double W = double(w_bend_(h, 0)) * hinge_mass_[h] * l0 * l0 / dt;
        for (int k = 0; k < 4; ++k) impulse_.row(v[k]) += W * grad.segment<3>(3 * k).transpose();
      }
    }
    // x^(l) = x^(l-1) + dt^2 a, a_i = impulse_i / (m_i dt)  (eq. 19); pins stay.
    for (int i = 0; i < g.nodes; ++i)
      if (!pinned[i]) x->row(i) += (dt / model.masses()[i]) * impulse_.row(i);
  }
  flops_ = network_->flops() + decoder_flops;
}

}  // namespace impulse
