#pragma once
// The MeshGraphNets baseline [Pfaff et al. 2021] on the same momentum step: a
// per-vertex acceleration decoder after the last layer, x = x_m + dt^2 a,
// finite-difference velocities (`mgn`), optionally followed by the velocity
// projection (`mgn-vp`). Nothing constrains its momentum. Output scaling:
// dt^2 a_i = a_hat_i * lbar_i, lbar_i the mean rest length of i's edges.
#include <memory>

#include "neural/graph_network.hpp"
#include "neural/neural_stepper.hpp"

namespace impulse {

class MeshGraphNetStepper final : public NeuralStepper {
 public:
  MeshGraphNetStepper(std::shared_ptr<const NetworkWeights> weights, NeuralOptions options);
  std::string name() const override { return options().velocity_projection ? "mgn-vp" : "mgn"; }

 protected:
  void bind(const Model& model) override;
  void predict(const Model& model, const State& start, const std::vector<char>& pinned,
               Positions* x) override;

 private:
  std::unique_ptr<GraphNetwork> network_;
  MatrixF accel_, empty_;
  MlpWorkspace workspace_;
};

}  // namespace impulse
