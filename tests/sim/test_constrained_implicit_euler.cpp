// ie-constrained: the momentum-conserving implicit-Euler optimum (Ipopt).
#include <cstdlib>
#include <stdexcept>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "neural/momentum_gnn_stepper.hpp"
#include "neural/velocity_projection.hpp"
#include "sim/constrained_implicit_euler_stepper.hpp"
#include "sim/diagnostics.hpp"
#include "sim/inertia_energy.hpp"
#include "sim/nlp_solver.hpp"
#include "sim/potential.hpp"
#include "tests/support/process_maps.hpp"
#include "tests/support/test_meshes.hpp"

namespace impulse::testing {
namespace {

Model soft_cube() { return cube_model(2, 0.2, {2e4, 0.4, 1000.0}, 1.0 / 30.0, Vec3::Zero()); }

State spinning_twisted(const Model& m) {
  State s = m.rest_state();
  const Vec3 c = center_of_mass(m.masses(), s.x, 0, m.vertex_count());
  for (int i = 0; i < s.x.rows(); ++i) {
    const Vec3 p = s.x.row(i).transpose() - c;
    s.x.row(i) = (c + Eigen::AngleAxisd(2.0 * p.y(), Vec3::UnitY()) * p).transpose();
  }
  const Vec3 v(0.2, 0.1, 0.0), w(1.0, 4.0, 0.5);
  for (int i = 0; i < s.x.rows(); ++i) s.v.row(i) = (v + w.cross(s.x.row(i).transpose() - c)).transpose();
  return s;
}

/// Phi for the step from `s` (inertia around the momentum step + elasticity).
double phi(const Model& m, const State& s, const Positions& x) {
  InertiaEnergy inertia(m.masses(), m.dt());
  inertia.set_target(ImplicitEulerStepper::momentum_step(m, s));
  return inertia.value(x) + m.elastic_energy(x);
}

Eigen::VectorXd targets(const Model& m, const State& s) {
  return ConstrainedImplicitEulerStepper::constraints(m, s, {0}, ImplicitEulerStepper::momentum_step(m, s));
}

// Ipopt is bound only through its module (sim/nlp_solver.hpp), on the first
// step that needs it: an implicit-Euler step maps neither.
TEST(NlpSolverModule, IpoptIsLoadedOnlyWhenAConstrainedStepNeedsIt) {
  if (nlp_solver_module_loaded()) GTEST_SKIP() << "an earlier test of this process took a constrained step";
  EXPECT_FALSE(mapped("libipopt")) << "Ipopt is loaded before any constrained step";
  EXPECT_FALSE(mapped("impulse_nlp_solver.so"));
  const Model m = soft_cube();
  const State s = spinning_twisted(m);
  State next;
  ImplicitEulerStepper ie;
  ie.step(m, s, &next);
  EXPECT_FALSE(mapped("libipopt")) << "an implicit-Euler step loaded Ipopt";
  ConstrainedImplicitEulerStepper iec;
  iec.step(m, s, &next);
  ASSERT_TRUE(iec.last_step_was_constrained());
  EXPECT_LT(iec.last_constraint_violation(), 1e-8);
  EXPECT_TRUE(nlp_solver_module_loaded());
  EXPECT_TRUE(mapped("impulse_nlp_solver.so"));
  EXPECT_TRUE(mapped("libipopt"));
}

TEST(NlpSolverModule, AModuleFromElsewhereIsRefusedByName) {
  if (nlp_solver_module_loaded()) GTEST_SKIP() << "an earlier test of this process loaded the module";
  const char* other = "/lib/x86_64-linux-gnu/libm.so.6";  // loads, but has no impulse_nlp_solver_api
  ASSERT_EQ(::setenv("IMPULSE_NLP_SOLVER", other, 1), 0);
  const Model m = soft_cube();
  const State s = spinning_twisted(m);
  State next;
  ConstrainedImplicitEulerStepper iec;
  try {
    iec.step(m, s, &next);
    ADD_FAILURE() << "took a constrained step through " << other;
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(other), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("another build"), std::string::npos) << e.what();
  }
  ::unsetenv("IMPULSE_NLP_SOLVER");
  EXPECT_FALSE(nlp_solver_module_loaded());
  iec.step(m, s, &next);  // the next call finds the real module
  EXPECT_TRUE(nlp_solver_module_loaded());
}

TEST(ConstrainedImplicitEuler, ConstraintsHoldAndThePotentialIsMinimalAmongFeasibleSteps) {
  const Model m = soft_cube();
  const State s = spinning_twisted(m);
  ConstrainedImplicitEulerStepper iec;
  State c, ie_next;
  iec.step(m, s, &c);
  ASSERT_TRUE(iec.last_step_was_constrained());
  const Eigen::VectorXd t = targets(m, s);
  const Eigen::VectorXd got = ConstrainedImplicitEulerStepper::constraints(m, s, {0}, c.x);
  EXPECT_LT((got - t).cwiseAbs().maxCoeff(), 1e-10 * t.cwiseAbs().maxCoeff());
  // IE itself violates the angular constraint (it dissipates angular momentum).
  ImplicitEulerStepper ie;
  ie.step(m, s, &ie_next);
  const double ie_violation =
      (ConstrainedImplicitEulerStepper::constraints(m, s, {0}, ie_next.x) - t).cwiseAbs().maxCoeff();
  EXPECT_GT(ie_violation, 1e-6 * t.cwiseAbs().maxCoeff());
  const double phi_c = phi(m, s, c.x);
  EXPECT_GE(phi_c, phi(m, s, ie_next.x) - 1e-12) << "the unconstrained optimum is a lower bound";
  // Feasible steps: the momentum step, and MomentumGNN's step (random weights)
  // projected onto the (linear) constraints with the smallest M-weighted change.
  EXPECT_LE(phi_c, phi(m, s, ImplicitEulerStepper::momentum_step(m, s)) + 1e-12);
  auto w = std::make_shared<const NetworkWeights>(random_weights(NetworkKind::MomentumGnn, NetworkBody::Solid, 8, 2, 3, 0.05));
  MomentumGnnStepper gnn(w, {});
  State g;
  gnn.step(m, s, &g);
  const Eigen::MatrixXd J = ConstrainedImplicitEulerStepper::constraint_jacobian(m, s, {0});
  Eigen::VectorXd Minv(3 * m.vertex_count());
  for (int i = 0; i < m.vertex_count(); ++i) Minv.segment<3>(3 * i).setConstant(1.0 / m.masses()[i]);
  const Eigen::VectorXd r = ConstrainedImplicitEulerStepper::constraints(m, s, {0}, g.x) - t;
  const Eigen::MatrixXd A = J * Minv.asDiagonal() * J.transpose();
  Positions feasible = g.x;
  flat(feasible) -= Minv.asDiagonal() * J.transpose() * A.ldlt().solve(r);
  ASSERT_LT((ConstrainedImplicitEulerStepper::constraints(m, s, {0}, feasible) - t).cwiseAbs().maxCoeff(),
            1e-9 * t.cwiseAbs().maxCoeff());
  EXPECT_LE(phi_c, phi(m, s, feasible) + 1e-12);
  std::cout << "  Phi: ie " << phi(m, s, ie_next.x) << ", ie-constrained " << phi_c << ", momentum step "
            << phi(m, s, ImplicitEulerStepper::momentum_step(m, s)) << ", projected MomentumGNN " << phi(m, s, feasible)
            << "\n";
}

TEST(ConstrainedImplicitEuler, StepFromAGivenIeSolutionReachesTheSameOptimum) {
  // compare's gaps hand over the IE optimum they solved instead of solving it twice.
  const Model m = soft_cube();
  const State s = spinning_twisted(m);
  ConstrainedImplicitEulerStepper full, warm;
  State c_full, c_warm, ie_next;
  full.step(m, s, &c_full);
  NewtonOptions tight;
  tight.tolerance = 1e-8;
  ImplicitEulerStepper ie(tight);
  ie.step(m, s, &ie_next);
  warm.step_from(m, s, ie_next, &c_warm);
  ASSERT_TRUE(warm.last_step_was_constrained());
  EXPECT_GT((c_warm.x - ie_next.x).cwiseAbs().maxCoeff(), 1e-8) << "the constraint moves the step";
  EXPECT_LT((c_warm.x - c_full.x).cwiseAbs().maxCoeff(), 1e-7);
  EXPECT_NEAR(phi(m, s, c_warm.x), phi(m, s, c_full.x), 1e-10 * std::abs(phi(m, s, c_full.x)));
  const Eigen::VectorXd t = targets(m, s);
  EXPECT_LT((ConstrainedImplicitEulerStepper::constraints(m, s, {0}, c_warm.x) - t).cwiseAbs().maxCoeff(),
            1e-10 * t.cwiseAbs().maxCoeff());
}

TEST(ConstrainedImplicitEuler, ReturnsTheIeStepWhenItAlreadyConserves) {
  const Model m = soft_cube();
  State s = m.rest_state();  // undeformed, translating, no rotation, no gravity
  s.v.rowwise() = Eigen::RowVector3d(0.5, -0.2, 0.1);
  ConstrainedImplicitEulerStepper iec;
  ImplicitEulerStepper ie;
  State c, i;
  iec.step(m, s, &c);
  ie.step(m, s, &i);
  EXPECT_LT((c.x - i.x).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(ConstrainedImplicitEuler, JacobianAndLagrangianHessianMatchFiniteDifferences) {
  const Model m = soft_cube();
  const State s = spinning_twisted(m);
  Positions x = ImplicitEulerStepper::momentum_step(m, s);
  flat(x) += random_vector(x.size(), 3, 0.002);
  const Eigen::MatrixXd J = ConstrainedImplicitEulerStepper::constraint_jacobian(m, s, {0});
  ASSERT_GT(J.norm(), 0.0);
  const double h = 1e-6;
  for (int k = 0; k < x.size(); k += 5) {
    Positions xp = x, xm = x;
    flat(xp)[k] += h;
    flat(xm)[k] -= h;
    const Eigen::VectorXd fd = (ConstrainedImplicitEulerStepper::constraints(m, s, {0}, xp) -
                                ConstrainedImplicitEulerStepper::constraints(m, s, {0}, xm)) / (2 * h);
    EXPECT_LT((fd - J.col(k)).norm(), 1e-6 * (1 + J.col(k).norm())) << "column " << k;
  }
  // The constraints are linear, so the Lagrangian's Hessian is Phi's: check the
  // exact (unprojected) Hessian Ipopt receives against differences of the gradient.
  InertiaEnergy inertia(m.masses(), m.dt());
  inertia.set_target(ImplicitEulerStepper::momentum_step(m, s));
  std::vector<const Energy*> terms{&inertia, m.internal_energies()[0].get()};
  Potential pot(terms, m.vertex_count());
  Eigen::VectorXd g0;
  std::vector<double> H;
  pot.gradient_and_hessian(x, false, &g0, &H);
  Eigen::SparseMatrix<double> Hs(pot.free_dof_count(), pot.free_dof_count());
  std::vector<Eigen::Triplet<double>> trip;
  const UpperPattern& p = pot.pattern();
  for (int c = 0; c < p.n; ++c)
    for (int q = p.col_ptr[c]; q < p.col_ptr[c + 1]; ++q) {
      trip.emplace_back(p.row_idx[q], c, H[q]);
      if (p.row_idx[q] != c) trip.emplace_back(c, p.row_idx[q], H[q]);
    }
  Hs.setFromTriplets(trip.begin(), trip.end());
  const Eigen::VectorXd dir = random_vector(x.size(), 9);
  Positions xp = x, xm = x;
  flat(xp) += h * dir;
  flat(xm) -= h * dir;
  Eigen::VectorXd gp, gm;
  std::vector<double> unused;
  pot.gradient_and_hessian(xp, false, &gp, &unused);
  pot.gradient_and_hessian(xm, false, &gm, &unused);
  const Eigen::VectorXd fd = (gp - gm) / (2 * h), Hd = Hs * dir;
  ASSERT_GT(Hd.norm(), 0.0);
  EXPECT_LT((fd - Hd).norm(), 1e-5 * Hd.norm());
}

TEST(ConstrainedImplicitEuler, IpoptFailureIsReportedWithItsStatus) {
  const Model m = soft_cube();
  const State s = spinning_twisted(m);
  ConstrainedOptions o;
  o.max_iterations = 1;
  o.tolerance = 1e-14;
  ConstrainedImplicitEulerStepper iec(o);
  State c;
  try {
    iec.step(m, s, &c);
    FAIL() << "one Ipopt iteration cannot reach 1e-14";
  } catch (const SimulationError& e) {
    EXPECT_NE(std::string(e.what()).find("Ipopt stopped with status Maximum_Iterations_Exceeded"), std::string::npos)
        << e.what();
  }
}

TEST(ConstrainedImplicitEuler, PinnedBodiesAreNotConstrained) {
  const TriMesh sheet = grid_sheet(3, 3, 0.3, 0.3);
  ModelBuilder b;
  b.add_shell("cloth", sheet.vertices, sheet.triangles, {1e5, 0.3, 1e-3, 200.0, 1.0});
  b.add_pins(0, {0});
  b.set_gravity(Vec3(0, -9.81, 0));
  b.set_time_step(0.01);
  const Model m = b.build();
  ConstrainedImplicitEulerStepper iec;
  ImplicitEulerStepper ie;
  State s = m.rest_state(), c, i;
  iec.step(m, s, &c);
  ie.step(m, s, &i);
  EXPECT_FALSE(iec.last_step_was_constrained());
  EXPECT_LT((c.x - i.x).cwiseAbs().maxCoeff(), 1e-14);
}

}  // namespace
}  // namespace impulse::testing
