#pragma once
// MomentumGNN [Wang et al. 2026, sec. 4]: after every message-passing layer,
// per-edge decoders read max(s_ij, s_ji) (eqs. 15, 17) and give a stretch
// impulse magnitude per edge and a bend magnitude per hinge; the impulses are
// w grad l and w_b grad theta (eqs. 16, 18), so they sum to zero force and
// zero torque; a_i = sum / (m_i dt) (eq. 19) moves the free vertices, and the
// next layer's edge MLP reads the recomputed strain and dihedral angle (eq. 20).
//
// Output scaling (so one network serves bodies of different sizes and masses):
//   w_e = w_hat_e * mbar_e * lrest_e / dt,   w_h = w_hat_h * mbar_h * lrest_h^2 / dt,
// mbar the mean mass of the stencil's vertices, lrest the rest length of the
// (hinge) edge: w_hat is the resulting displacement in units of the rest length.
// Impulse assembly and positions are double precision; the MLPs are float32.
//
// Rest anchoring (NetworkWeights::rest_anchored, docs/neural.md): w_hat is
// replaced by w_hat(x) - w_hat(rest), the network's own output on the
// undeformed state subtracted layer by layer, so that an undeformed x_m gets
// exactly zero impulse (implicit Euler's answer: grad E(x_m) = 0 there). The
// rest outputs depend on topology, rest shape, materials, pins and dt only:
// computed once, again when the pin set or dt changes. Where the network's
// inputs at x_m are bitwise those of the rest pass, its outputs are too, every
// layer's impulse is zero, and the network is skipped (NeuralOptions::skip_at_rest).
#include <memory>

#include "neural/features.hpp"
#include "neural/graph_network.hpp"
#include "neural/impulse_assembly.hpp"
#include "neural/neural_stepper.hpp"
#include "neural/rest_input_test.hpp"

namespace impulse {

class MomentumGnnStepper final : public NeuralStepper {
 public:
  MomentumGnnStepper(std::shared_ptr<const NetworkWeights> weights, NeuralOptions options);
  std::string name() const override { return "momentum-gnn"; }

 protected:
  void bind(const Model& model) override;
  void predict(const Model& model, const State& start, const std::vector<char>& pinned,
               Positions* x) override;

 private:
  /// geometry_: eq. 20's per-layer edge inputs at x; with hinge_gradient,
  /// hinge_gradient_ too (d theta / dx at x, for move).
  void layer_geometry(const Positions& x, bool hinge_gradient);
  /// geometry_ from raw per-edge strain, dihedral deviation and volume ratio.
  void fill_geometry(const std::vector<double>& strain, const std::vector<double>& dihedral,
                     const std::vector<double>& ratio);
  /// Layer l of the network on geometry_, and its decoders on the pooled
  /// edge latents into w_stretch_ (E x 1) and w_bend_ (H x 1), less layer l's
  /// rest outputs when anchored; times added to *t unless null. Returns the
  /// decoders' floating-point operations.
  double process_and_decode(int l, bool anchored, NeuralPhaseTimes* t);
  /// Rows [begin, end) of w_stretch_ from those edges' pooled rows (GraphNetwork::PooledEdges).
  void decode_stretch_rows(int l, const NetworkLayer& L, bool anchored, long begin, long end, const float* pooled,
                           StageTimes& stages);
  /// The pooled rows of the hinge edges among [begin, end), into hinge_pooled_.
  void keep_hinge_rows(long begin, long end, const float* pooled, StageTimes& stages);
  /// The impulses of w_stretch_, w_bend_ and the move of the free vertices of *x (eq. 19).
  void move(const Model& model, const std::vector<char>& pinned, Positions* x);
  /// RestInputTest at (x_m, x_start), timed as input preparation: true skips
  /// the network without building its inputs; false leaves it to the exact test.
  bool inputs_certainly_at_rest(const Positions& x_m, const Positions& x_start);
  /// The node features (pins, materials, dt), computed again only when the
  /// pin set or dt changes.
  const MatrixF& node_features_for(const Model& model, const std::vector<char>& pinned);
  /// rest_stretch_, rest_bend_: the decoders' outputs, layer by layer, on the
  /// undeformed state with these node features, unless already computed for
  /// this pin set and dt.
  void update_rest_anchors(const Model& model, const std::vector<char>& pinned, const MatrixF& node_features);

  std::unique_ptr<GraphNetwork> network_;
  std::unique_ptr<ImpulseAssembly> assembly_;
  std::vector<double> edge_mass_, hinge_mass_, strain_, dihedral_, volume_ratio_;
  MatrixF geometry_, hinge_pooled_, w_stretch_, w_bend_;
  MlpWorkspace workspace_;
  std::vector<HingeGradient> hinge_gradient_;  // d theta / dx at x^(l-1), per hinge
  std::vector<double> hinge_weight_;           // w_h of eq. 18, per hinge
  std::vector<MatrixF> rest_stretch_, rest_bend_;  // per layer: E x 1, H x 1 (rest anchoring)
  std::unique_ptr<MomentumGnnEdgeFeatures> edge_features_;  // the rest mesh's columns, once per model
  MatrixF edge_features_at_x_m_;                  // this pass's edge features
  std::vector<double> start_strain_;              // strain at the step's start, per undirected edge
  MatrixF node_features_;                         // for node_pinned_ and node_dt_
  std::vector<char> node_pinned_;
  double node_dt_ = 0;
  MatrixF rest_geometry_;                         // the rest pass's layer inputs (NeuralOptions::skip_at_rest)
  std::unique_ptr<RestInputTest> rest_input_test_;  // skip_at_rest without building the inputs
  std::vector<char> rest_pinned_;                  // the pin set and dt they were computed for
  double rest_dt_ = 0;
  Positions edge_impulse_;
};

}  // namespace impulse
