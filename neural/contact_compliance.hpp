#pragma once
// The compliant contact solve after a network pass (the neural steppers'
// option contact_solve "compliance"; docs/neural.md, "Compliant contact").
//
// The network predicts x_net, the minimizer of the step potential Phi without
// contact (eq. 9) from the momentum step's target. Contact then adds forces
// f_c >= 0 (N) along the outward normals n_c of the vertices c in a collider's
// contact layer, and to first order they move the minimizer by the body's
// linear response:
//   x = x_net + H0^{-1} C^T f,    C = the rows n_c^T at the contact vertices,
// with H0 = M/dt^2 + H_elastic(rest), pins removed (sim/rest_step_hessian.hpp),
// factored once per model and pin set. Each force is the contact penalty's,
// f_c = m_c kappa (d_hat - d_c(x))_+, with d_c linear along n_c:
//   d_c(x) = d_c(x_net) + n_c . (H0^{-1} C^T f)_c.
// That is the linear complementarity problem
//   w = (W + D^{-1}) f + (d - d_hat) >= 0,  f >= 0,  f . w = 0,
//   W = C H0^{-1} C^T,  D = diag(m_c kappa),
// a strictly convex QP solved exactly (sim/nonnegative_qp.hpp). Unlike the
// per-vertex separation of the coupled passes, the solve sees how a push on one
// vertex lifts its neighbours and the body, so a ball resting on a few vertices
// is held in one network pass, and a force can also shrink between rounds.
// While the correction moves further vertices into the layer, another round
// re-linearizes at the corrected positions with them added (at most
// kMaxRounds; the caller separates any still entering per vertex); a round's
// forces replace the last one's, so they can shrink.
//
// Momentum: H0 T = M T / dt^2 for a rigid translation T (the elastic energy is
// translation invariant), so sum_i m_i dx_i / dt = dt sum_c f_c n_c exactly:
// the correction carries the contact impulse and nothing else. correct()
// returns that impulse as a displacement of the momentum step's target,
// dt^2 f_c n_c / m_c at each contact vertex, for the velocity projection.
//
// The columns H0^{-1} e of each vertex ever in contact (3 per vertex, one
// triangular solve pair each) are kept until the model or the pin set changes,
// or until they would pass their budget (512 MB by default; then they are dropped and
// computed again as needed). It is meant for bodies that rest on few
// vertices: the QP's active-set steps cost O(k^3) for k vertices in contact.
#include <vector>

#include <Eigen/Core>

#include "sim/cholmod_solver.hpp"
#include "sim/contact_system.hpp"
#include "sim/rest_step_hessian.hpp"

namespace impulse {

class Model;

struct ComplianceStats {
  int contacts = 0;  ///< vertices in the last round's solve
  int rounds = 0;
  int qp_iterations = 0;
  int columns_computed = 0;  ///< vertices whose response columns this step computed
  /// Vertices that entered the contact layer after the last round allowed
  /// (max_rounds): left for the caller's per-vertex separation.
  int unresolved = 0;
};

class ContactCompliance {
 public:
  static constexpr int kMaxRounds = 4;
  static constexpr double kResponseBudgetBytes = 512.0 * 1024 * 1024;

  /// response_budget_bytes: the most the response columns may hold;
  /// max_rounds: linearized solves per step.
  explicit ContactCompliance(const Model& model, double response_budget_bytes = kResponseBudgetBytes,
                             int max_rounds = kMaxRounds);
  /// Moves *x (the network's prediction) by H0^{-1} C^T f and returns the
  /// contact impulse as a displacement of the momentum step's target (zero
  /// rows away from contact).
  Positions correct(const Model& model, const MomentumStepContact& contact, double t_end,
                    const std::vector<char>& pinned, Positions* x);
  const ComplianceStats& last_stats() const { return stats_; }

 private:
  struct Contact {
    int vertex;
    Vec3 normal;    ///< fixed at the round the vertex entered
    double force;   ///< N, along normal
  };
  void update_pins(const Model& model, const std::vector<char>& pinned);
  /// H0^{-1} for the 3 dofs of vertex v: (free dofs) x 3, computed on first use.
  const Eigen::MatrixXd& response(int v);
  void drop_responses();
  /// Adds the contact vertices of x not yet in `contacts` (distance below d_hat).
  void add_entering(const MomentumStepContact& contact, const Positions& x, double t_end,
                    const std::vector<char>& pinned, std::vector<Contact>* contacts) const;
  /// One linearized solve: the new forces, and x moved by the change of response.
  void solve_round(const MomentumStepContact& contact, double t_end, std::vector<Contact>* contacts,
                   Positions* x);

  RestStepHessian hessian_;
  CholmodSolver cholmod_;
  std::vector<char> factored_pins_;
  bool factored_ = false;
  std::vector<Eigen::MatrixXd> responses_;  ///< per vertex; empty until used
  double response_budget_;
  int max_rounds_;
  double response_bytes_ = 0.0;             ///< held by responses_
  int drops_ = 0;                           ///< times responses_ was dropped
  Eigen::VectorXd masses_;
  ComplianceStats stats_;
};

}  // namespace impulse
