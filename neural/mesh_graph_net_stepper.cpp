#include "neural/mesh_graph_net_stepper.hpp"

#include "neural/features.hpp"
#include "sim/phase_clock.hpp"

namespace impulse {

MeshGraphNetStepper::MeshGraphNetStepper(std::shared_ptr<const NetworkWeights> weights,
                                         NeuralOptions options)
    : NeuralStepper(std::move(weights), options) {
  if (this->weights().kind != NetworkKind::MeshGraphNet)
    throw std::invalid_argument("the mgn steppers need mgn weights, got " +
                                to_string(this->weights().kind));
}

void MeshGraphNetStepper::bind(const Model&) {
  network_ = std::make_unique<GraphNetwork>(weights(), graph());
}

void MeshGraphNetStepper::predict(const Model& model, const State& start,
                                  const std::vector<char>& pinned, Positions* x) {
  const NetworkWeights& w = weights();
  const MeshGraph& g = graph();
  NeuralPhaseTimes* t = times();
  network_->reset_flops();
  network_->set_times(t);
  MatrixF node_features, edge_features;
  {
    PhaseClock clock(&t->features_ms);
    node_features = mgn_node_features(model, w, pinned, start.v);
    edge_features = mgn_edge_features(g, w, rest_positions(), *x);
  }
  network_->encode(node_features, edge_features);
  for (int l = 0; l < w.layer_count(); ++l) {
    PhaseClock clock(&t->layer_ms[l]);
    network_->process(l, empty_);
  }
  w.decoder.apply(network_->nodes(), &accel_, &workspace_, t);
  PhaseClock clock(&t->impulse_ms);  // here the position update from the decoded accelerations
  for (int i = 0; i < g.nodes; ++i)
    if (!pinned[i])
      for (int c = 0; c < 3; ++c) (*x)(i, c) += double(accel_(i, c)) * g.mean_rest_length[i];
  flops_ = network_->flops() + w.decoder.flops(g.nodes);
}

}  // namespace impulse
