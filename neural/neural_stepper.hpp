#pragma once
// What the neural steppers share (docs/design.md, Neural steppers):
//   1. the momentum step x_m = x_n + dt v_n + dt^2 g, pinned vertices at their
//      prescribed positions, and contact resolved per vertex in it (the only
//      momentum-changing impulses besides gravity and pins);
//   2. the network's prediction x_{n+1} from x_m (derived classes), and, with
//      colliders and contact_after_network (the default), a second per-vertex
//      contact solve, penalty only, on that prediction (a departure from the
//      paper: docs/neural.md), repeated contact_iterations times from x_m plus
//      the contact displacement so far, optionally spread over the contact
//      vertices' k-rings (contact_spread_rings);
//   2a. with line_search (the default), each prediction moved to the lowest
//      step potential on the ray from x_m through it (neural/network_line_search.hpp);
//   2c. with refine_iterations k > 0, k ie-qn iterations (L-BFGS on the full
//      eq. 9 potential, contact and friction included) from that prediction: the
//      speed-accuracy knob, k = 0 the pure network, large k implicit Euler
//      (docs/neural.md, "Refinement");
//   3. v_{n+1} = (x_{n+1} - x_n) / dt, and, when enabled, the velocity projection
//      (eqs. 21-26) of every free body onto the momentum of its momentum step.
//
// Projection rule with pins: a body with active pins exchanges momentum with
// them, so it is not projected (and its pinned vertices keep their prescribed
// velocities); every body without pins is projected onto its own targets
// P = sum m (x_m - x_n)/dt and L = sum m x_m x (x_m - x_n)/dt, which include
// gravity and contact impulses of the momentum step (x_m there includes the
// displacement of the second contact solve, so its impulse is kept too).
//
// The network runs on the model's vertices renumbered in bandwidth order
// (neural/vertex_order.hpp): predict() and everything the derived steppers
// hold (graph(), masses(), rest_positions()) are in that order; the momentum
// step, contact, line search, refinement and projection stay in the model's.
//
// A scene outside the ranges the weights were trained on is refused, saying
// which quantity is outside and by how much, unless allow_out_of_range is set
// (then a warning is printed once).
#include <memory>

#include "neural/contact_impulse_spread.hpp"
#include "neural/mesh_graph.hpp"
#include "neural/network_line_search.hpp"
#include "neural/network_weights.hpp"
#include "neural/vertex_order.hpp"
#include "sim/quasi_newton_stepper.hpp"
#include "sim/stepper.hpp"

namespace impulse {

struct NeuralOptions {
  bool velocity_projection = true;
  bool allow_out_of_range = false;
  /// Resolve contact a second time, per vertex and without friction, on the
  /// network's output (docs/neural.md, "Contact after the network").
  bool contact_after_network = true;
  /// Network passes per step with contact after the network: pass k + 1 runs
  /// the network again from the momentum step plus the contact displacements
  /// of passes 1..k (docs/neural.md, "Coupled contact"). 1: a single pass.
  int contact_iterations = 1;
  /// With contact after the network: the compliant contact solve
  /// (neural/contact_compliance.hpp; docs/neural.md, "Compliant contact")
  /// in place of the per-vertex separation, after one network pass. It needs
  /// contact_iterations = 1.
  bool contact_compliance = false;
  /// With colliders: spread every contact displacement the network's target
  /// receives (the momentum step's and, between passes, the second contact
  /// solve's) over the contact vertex's k-ring in proportion to mass
  /// (neural/contact_impulse_spread.hpp; docs/neural.md). 0: per vertex.
  int contact_spread_rings = 0;
  /// ie-qn iterations on the full step potential after the network (and its
  /// contact solve), before the velocities (docs/neural.md, "Refinement").
  /// 0: none, the stepper as without the option, bit for bit.
  int refine_iterations = 0;
  /// Moves each network prediction to the lowest step potential on the ray
  /// from the momentum step through it (neural/network_line_search.hpp;
  /// docs/neural.md, "Line search along the network's step"). Off: the
  /// network's prediction as it is, bit for bit.
  bool line_search = true;
  /// The network's matrix products in bfloat16 with float32 accumulation
  /// (neural/matrix_product.hpp; CPUs with AVX-512 BF16). Off: float32, the
  /// precision the networks were trained and the parity tests run in.
  bool bf16 = false;
  /// A rest-anchored MomentumGNN skips its network where every input the
  /// network reads at the momentum step (the edge features and the first
  /// layer's geometry, float32) is bitwise the rest pass's: its output there is
  /// exactly the rest output the anchoring subtracts, so every layer's impulse
  /// is zero and the step is x_m, bit for bit as with the network run (a body
  /// in free flight, undeformed; docs/neural.md, "Rest anchoring"). Off: the
  /// network always runs (for timing it).
  bool skip_at_rest = true;
};

/// What is wrong with contact_compliance's combination with the other
/// options, to follow "contact_compliance" in an error (empty: nothing). The
/// stepper throws it; the scene reader names the option's JSON path with it.
std::string contact_compliance_conflict(const NeuralOptions& options);

class NeuralStepper : public Stepper {
 public:
  NeuralStepper(std::shared_ptr<const NetworkWeights> weights, NeuralOptions options);
  ~NeuralStepper() override;
  const NetworkWeights& weights() const { return *weights_; }
  const NeuralOptions& options() const { return options_; }
  /// Floating-point operations of the network in the last step.
  double last_flops() const { return flops_; }

  /// Throws std::invalid_argument when the model is outside the trained ranges
  /// (or has bodies of the other kind); returns the warnings otherwise.
  std::vector<std::string> check_model(const Model& model) const;
  /// The same with the model's graph already built.
  std::vector<std::string> check_model(const Model& model, const MeshGraph& graph) const;

 protected:
  void do_step(const Model& model, const State& state, State* next, StepStats* stats) final;
  void do_prepare(const Model& model) final;
  /// Predicts end-of-step positions into *x (holding x_m on entry); pinned
  /// vertices must be left unchanged. start, pinned and *x are in network
  /// vertex order (order()); model's per-body data reads the same in both.
  virtual void predict(const Model& model, const State& start, const std::vector<char>& pinned,
                       Positions* x) = 0;
  virtual void bind(const Model& model) = 0;
  /// The bound model's graph, lumped masses (kg) and rest positions (m), in
  /// network vertex order.
  const MeshGraph& graph() const { return graph_; }
  const Eigen::VectorXd& masses() const { return masses_; }
  const Positions& rest_positions() const { return rest_; }
  const VertexOrder& order() const { return order_; }
  /// The running step's phase times, for predict() to add its parts to.
  NeuralPhaseTimes* times() const { return times_; }
  double flops_ = 0;
  /// Set by predict() where it left *x at x_m without running the network
  /// (NeuralOptions::skip_at_rest): the line search is then skipped too (along
  /// a zero step it returns x_m unchanged) and the pass counts no layers.
  bool skipped_network_ = false;

 private:
  /// The step's start and pin mask in network order, once per step (every
  /// pass of the step reads them).
  void order_step_inputs(const State& start, const std::vector<char>& pinned);
  /// Step 2 and 2a: the prediction from x_m (in *x), then its line search;
  /// the start and pins from order_step_inputs.
  void predict_and_search(const Model& model, const Positions& x_m, Positions* x);
  /// Step 2b by the coupled passes (contact_iterations).
  void separate_in_passes(const Model& model, const State& state, const std::vector<char>& pinned,
                         Positions* x_m, Positions* x);
  /// Step 2c: options().refine_iterations ie-qn iterations from *x.
  void refine(const Model& model, const State& state, Positions* x, StepStats* stats);

  std::shared_ptr<const NetworkWeights> weights_;
  NeuralOptions options_;
  std::uint64_t bound_ = 0;  ///< Model::id() of the model the graph and caches are for
  VertexOrder order_;        ///< the network's vertex numbers for the bound model
  MeshGraph graph_;          ///< in network order
  Eigen::VectorXd masses_;   ///< in network order
  Positions rest_;           ///< in network order
  State start_in_network_order_;   ///< predict()'s start of this step (order_step_inputs)
  Positions x_in_network_order_;   ///< predict()'s positions
  std::vector<char> pinned_in_network_order_;
  std::unique_ptr<class MomentumStepContact> contact_;
  std::unique_ptr<ContactImpulseSpread> spread_;
  std::unique_ptr<class ContactCompliance> compliance_;  ///< with contact_compliance and colliders
  std::unique_ptr<QuasiNewtonStepper> refiner_;  ///< with refine_iterations > 0
  std::unique_ptr<NetworkLineSearch> line_search_;  ///< with line_search, for the bound model
  NeuralPhaseTimes* times_ = nullptr;
  int network_passes_ = 0;  ///< passes of this step that ran the network
};

}  // namespace impulse
