// Issue 22's corpus of hard start states for the reference stepper: solids and
// cloth with random noise at several amplitudes, compressed and crumpled cloth,
// a folded sheet, a squashed cube and a nearly flattened tet. From every one,
// `ie` at tolerance 1e-6 (compare's reference and gap tolerance) must converge
// within 30 Newton iterations (one state is known to need more, and is held
// to its measured count); a failure names the state and its count. The
// shipped networks' states on the paper scenes are the other half of the
// corpus: tests/python/test_reference_network_states.py (they need the
// weights and the scenes' meshes; `python3 -m impulse.reference_corpus`
// measures them, docs/physics.md).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <map>
#include <string>

#include "sim/implicit_euler_stepper.hpp"
#include "sim/inertia_energy.hpp"
#include "sim/newton_solver.hpp"
#include "sim/potential.hpp"
#include "sim/model_builder.hpp"
#include "tests/support/test_meshes.hpp"

namespace impulse::testing {
namespace {

constexpr double kDt = 0.01;
constexpr int kIterationGoal = 30;
/// States still above the goal, with a bound at the count measured when this
/// was written (docs/physics.md, "Hard start states": 40; 38 since the hinges'
/// Gauss-Newton matrix, the 2 left as room for a platform's rounding): a
/// regression past it fails.
const std::map<std::string, int> kKnownAboveGoal = {{"cloth_compressed_to_70pct", 40}};
const Vec3 kGravity(0.0, -9.81, 0.0);

struct StartState {
  std::string name;
  std::function<Model()> model;
  std::function<State(const Model&)> state;
};

Model solid_cube() { return cube_model(4, 0.2, {1e5, 0.4, 1000.0}, kDt, kGravity); }
constexpr double kCubeEdge = 0.2 / 4;

Model cloth_sheet() {
  const TriMesh sheet = grid_sheet(16, 16, 0.6, 0.6);
  ModelBuilder b;
  b.add_shell("cloth", sheet.vertices, sheet.triangles, {1e5, 0.3, 1e-3, 200.0, 1.0});
  b.set_time_step(kDt);
  b.set_gravity(kGravity);
  return b.build();
}
constexpr double kClothEdge = 0.6 / 16;

/// Rest positions plus uniform noise of `amplitude` (m) on every coordinate, and
/// random velocities up to 0.5 m/s.
State noisy(const Model& model, double amplitude, unsigned seed) {
  State s = model.rest_state();
  const int n = static_cast<int>(s.x.size());
  s.x += Eigen::Map<const Positions>(random_vector(n, seed, amplitude).data(), s.x.rows(), 3);
  s.v = Eigen::Map<const Positions>(random_vector(n, seed + 1, 0.5).data(), s.x.rows(), 3);
  return s;
}

/// The sheet compressed in its plane to `factor` of its size around its centre,
/// with a small out-of-plane noise (crumpled) that breaks the flat symmetry.
State compressed_sheet(const Model& model, double factor, unsigned seed) {
  State s = noisy(model, 0.02 * kClothEdge, seed);
  s.v.setZero();
  for (int i = 0; i < s.x.rows(); ++i) {
    s.x(i, 0) = 0.3 + factor * (s.x(i, 0) - 0.3);
    s.x(i, 2) = 0.3 + factor * (s.x(i, 2) - 0.3);
  }
  return s;
}

/// The half x > 0.3 folded over onto the other half, 1 cm above it.
State folded_sheet(const Model& model) {
  State s = model.rest_state();
  for (int i = 0; i < s.x.rows(); ++i)
    if (s.x(i, 0) > 0.3) {
      s.x(i, 1) = 0.01;
      s.x(i, 0) = 0.6 - s.x(i, 0);
    }
  return s;
}

/// One tet's first vertex moved towards its opposite face, to 2 % of its height.
State flattened_tet(const Model& model) {
  State s = model.rest_state();
  const TetList& tets = model.bodies()[0].tets;
  const int t = static_cast<int>(tets.rows()) / 2;
  const Vec3 a = s.x.row(tets(t, 1)), b = s.x.row(tets(t, 2)), c = s.x.row(tets(t, 3));
  const Vec3 normal = (b - a).cross(c - a).normalized();
  const Vec3 p = s.x.row(tets(t, 0));
  s.x.row(tets(t, 0)) = (p - 0.98 * normal.dot(p - a) * normal).transpose();
  return s;
}

State squashed(const Model& model, double factor) {
  State s = model.rest_state();
  s.x.col(1) *= factor;
  return s;
}

std::vector<StartState> corpus() {
  std::vector<StartState> c;
  for (double f : {0.01, 0.05, 0.2}) {
    const std::string pct = std::to_string(int(std::lround(100 * f)));
    c.push_back({"solid_noise_" + pct + "pct_of_edge", solid_cube,
                 [f](const Model& m) { return noisy(m, f * kCubeEdge, 3); }});
    c.push_back({"cloth_noise_" + pct + "pct_of_edge", cloth_sheet,
                 [f](const Model& m) { return noisy(m, f * kClothEdge, 5); }});
  }
  for (double f : {0.9, 0.7})
    c.push_back({"cloth_compressed_to_" + std::to_string(int(std::lround(100 * f))) + "pct", cloth_sheet,
                 [f](const Model& m) { return compressed_sheet(m, f, 7); }});
  c.push_back({"cloth_folded_in_half", cloth_sheet, folded_sheet});
  c.push_back({"solid_squashed_to_50pct", solid_cube, [](const Model& m) { return squashed(m, 0.5); }});
  c.push_back({"solid_tet_flattened_to_2pct", solid_cube, flattened_tet});
  return c;
}

void PrintTo(const StartState& s, std::ostream* os) { *os << s.name; }

class ReferenceStartCorpus : public ::testing::TestWithParam<StartState> {};

TEST_P(ReferenceStartCorpus, IeConvergesWithinThirtyIterations) {
  const StartState& start = GetParam();
  const Model model = start.model();
  const State s = start.state(model);
  NewtonOptions options;
  options.tolerance = 1e-6;
  options.max_iterations = 200;
  ImplicitEulerStepper ie(options);
  State next;
  ie.step(model, s, &next);
  const StepStats& stats = ie.last_stats();
  ASSERT_TRUE(next.x.allFinite()) << start.name;
  EXPECT_TRUE(stats.converged) << start.name << ": not converged after " << stats.iterations
                               << " iterations, stop " << stop_reason_name(stats.stop_reason);
  const auto known = kKnownAboveGoal.find(start.name);
  const int bound = known == kKnownAboveGoal.end() ? kIterationGoal : known->second;
  EXPECT_LE(stats.iterations, bound) << start.name << ": " << stats.iterations << " Newton iterations (goal "
                                     << kIterationGoal << ")";
  std::printf("[ corpus   ] %-32s %3d iterations, %s\n", start.name.c_str(), stats.iterations,
              stop_reason_name(stats.stop_reason));
  if (std::getenv("CORPUS_TRACE"))  // CORPUS_TRACE=1 build/bin/test_sim --gtest_filter='*Corpus*': every iteration
    for (const NewtonIteration& r : stats.newton_trace)
      std::printf("  step %.2e grad %.2e alpha %.3g dec %.2e exact %d shift %.3g f %d c %d\n", r.step_inf, r.gradient_inf,
                  r.alpha, r.decrease, int(r.exact), r.shift, r.factorizations, r.chord_steps);
}

INSTANTIATE_TEST_SUITE_P(HardStarts, ReferenceStartCorpus, ::testing::ValuesIn(corpus()),
                         [](const ::testing::TestParamInfo<StartState>& p) { return p.param.name; });

}  // namespace
}  // namespace impulse::testing

namespace impulse::testing {
namespace {

/// The cube with `count` of its interior vertices thrown by up to 2.5 edges
/// along each axis (uniform): dozens of tets inverted, some deeply, the kind of state
/// a network's step on an irregular mesh leaves (docs/physics.md, "From the
/// Armadillo's network states").
State tangled_cube(const Model& model, int count, unsigned seed) {
  State s = model.rest_state();
  std::vector<int> interior;
  for (int i = 0; i < s.x.rows(); ++i)
    if ((s.x.row(i).array() > 1e-9).all() && (s.x.row(i).array() < 0.2 - 1e-9).all()) interior.push_back(i);
  const Eigen::VectorXd kick = random_vector(3 * count, seed, 2.5 * kCubeEdge);
  for (int k = 0; k < count; ++k)
    s.x.row(interior[(7 * k + seed) % interior.size()]) += kick.segment<3>(3 * k).transpose();
  return s;
}

int inverted_tets(const Model& model, const Positions& x) {
  std::vector<char> marks;
  model.internal_energies()[0]->mark_inverted(x, &marks);
  return int(std::count(marks.begin(), marks.end(), 1));
}

// Before the inversion guard was limited to untangled starts
// (Potential::steps_into_inversion), 11 of these 12 stalled after 12-27
// iterations (and ran to the 200 cap before the stall stop).
TEST(ReferenceStalls, ATangledCubeConvergesWithinTheGoalAndEndsUninverted) {
  const Model model = solid_cube();
  NewtonOptions options;
  options.tolerance = 1e-6;
  options.max_iterations = 200;
  for (unsigned seed = 1; seed <= 12; ++seed) {
    ImplicitEulerStepper ie(options);
    const State start = tangled_cube(model, 12, seed);
    ASSERT_GT(inverted_tets(model, start.x), 0) << "seed " << seed << ": the start is not tangled";
    State next;
    ie.step(model, start, &next);
    const StepStats& stats = ie.last_stats();
    std::printf("[ tangled  ] seed %2u: %2d inverted, %3d iterations, %s\n", seed, inverted_tets(model, start.x),
                stats.iterations, stop_reason_name(stats.stop_reason));
    EXPECT_TRUE(stats.converged) << "seed " << seed << ": " << stop_reason_name(stats.stop_reason);
    EXPECT_LE(stats.iterations, kIterationGoal) << "seed " << seed;
    EXPECT_EQ(inverted_tets(model, next.x), 0) << "seed " << seed << ": ends tangled";
  }
}

/// A term with no energy whose one stencil counts as inverted once vertex 0
/// leaves where it was marked: every step that moves vertex 0 trips the
/// inversion guard, or, with `tangled`, vertex 0 counts as inverted from the
/// start and the guard is off.
class Tripwire : public Energy {
 public:
  Tripwire(const Vec3& anchor, bool tangled) : anchor_(anchor), tangled_(tangled) {}
  std::string name() const override { return "tripwire"; }
  int stencil_size() const override { return 1; }
  int stencil_count() const override { return 1; }
  const int* stencil_vertices(int) const override { return &vertex_; }
  void evaluate_values(const Positions&, double* values) const override { values[0] = 0; }
  void evaluate_derivatives(const Positions&, bool, double* g, double* h) const override {
    std::fill(g, g + 3, 0.0);
    if (h) std::fill(h, h + 9, 0.0);
  }
  void evaluate_values_and_slopes(const Positions&, const Positions&, double* v, double* s) const override {
    v[0] = s[0] = 0;
  }
  void mark_inverted(const Positions& x, std::vector<char>* inverted) const override {
    inverted->assign(1, tangled_ || x.row(0).transpose() != anchor_);
  }

 private:
  int vertex_ = 0;
  Vec3 anchor_;
  bool tangled_;
};

StepStats minimize_with_tripwire(bool tangled) {
  const int n = 4;
  InertiaEnergy inertia(Eigen::VectorXd::Ones(n), kDt);
  Positions x = Positions::Zero(n, 3);
  inertia.set_target(Positions::Constant(n, 3, 0.01));  // the optimum: every vertex 1 cm away
  Tripwire tripwire(Vec3::Zero(), tangled);
  Potential potential({&inertia, &tripwire}, n);
  NewtonOptions options;
  options.tolerance = 1e-6;
  options.max_iterations = 200;
  NewtonSolver solver(options);
  StepStats stats;
  solver.minimize(&potential, kDt, 1.0, true, &x, &stats);
  return stats;
}

TEST(ReferenceStalls, AGuardThatBlocksEveryStepStopsAsStalledLongBeforeTheCap) {
  const StepStats blocked = minimize_with_tripwire(false);
  EXPECT_EQ(blocked.stop_reason, StopReason::Stalled) << stop_reason_name(blocked.stop_reason);
  EXPECT_FALSE(blocked.converged);
  EXPECT_LT(blocked.iterations, 60);
  // The same guard from a start it already counts as inverted lets Newton go.
  const StepStats free = minimize_with_tripwire(true);
  EXPECT_TRUE(free.converged) << stop_reason_name(free.stop_reason);
  EXPECT_LE(free.iterations, 3);
}

}  // namespace
}  // namespace impulse::testing
