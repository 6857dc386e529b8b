#include <gtest/gtest.h>

#include "scenes/stepper_factory.hpp"
#include "sim/implicit_euler_stepper.hpp"

namespace impulse {
namespace {

TEST(StepperFactory, MakesTheImplicitEulerStepperWithOptions) {
  auto s = make_stepper("ie", {{"tolerance", 1e-7}, {"max_iterations", 7}, {"projection", "always"}});
  ASSERT_EQ(s->name(), "ie");
  const auto& ie = dynamic_cast<const ImplicitEulerStepper&>(*s);
  EXPECT_EQ(ie.options().tolerance, 1e-7);
  EXPECT_EQ(ie.options().max_iterations, 7);
  EXPECT_EQ(ie.options().projection, HessianProjection::Always);
  auto shifted = make_stepper("ie", {{"projection", "shifted"}});
  EXPECT_EQ(dynamic_cast<const ImplicitEulerStepper&>(*shifted).options().projection, HessianProjection::Shifted);
}

TEST(StepperFactory, UnknownNameListsTheValidOnes) {
  try {
    make_stepper("rk4");
    FAIL();
  } catch (const StepperConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("unknown stepper 'rk4' (valid: ie"), std::string::npos)
        << e.what();
  }
}

// Each (options, message fragment): make_stepper(name) refuses the options with
// a message that contains the fragment (and names the JSON path steppers.<name>).
template <size_t N>
void expect_option_errors(const std::string& name, const std::pair<nlohmann::json, std::string> (&cases)[N]) {
  for (const auto& [options, fragment] : cases) {
    try {
      make_stepper(name, options, "steppers." + name);
      FAIL() << fragment;
    } catch (const StepperConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
  }
}

TEST(StepperFactory, BadOptionsNameTheirPath) {
  const std::pair<nlohmann::json, std::string> cases[] = {
      {{{"tolerance", -1}}, "steppers.ie.tolerance: expected a number in (0, inf), got -1"},
      {{{"max_iterations", 2.5}}, "steppers.ie.max_iterations: expected an integer, got a number 2.5"},
      {{{"projection", "sometimes"}}, "steppers.ie.projection: expected"},
      {{{"tolerence", 1e-3}}, "steppers.ie.tolerence: unknown option for the ie stepper (valid here: max_iterations, projection, tolerance)"},
  };
  expect_option_errors("ie", cases);
}

TEST(StepperFactory, AnUnknownOptionListsEveryValidOneAbsentOnesToo) {
  const std::pair<nlohmann::json, std::string> cases[] = {
      {{{"tolerence", 1e-10}},
       "steppers.ie-constrained.tolerence: unknown option for the ie-constrained stepper (valid here: ie, "
       "linear_solver, max_iterations, print_level, tolerance)"},
      {{{"ie", {{"projection", "sometimes"}}}},
       "steppers.ie-constrained.ie.projection: expected one of \"always\", \"adaptive\", \"never\", \"shifted\", got \"sometimes\""},
  };
  expect_option_errors("ie-constrained", cases);
}

TEST(StepperFactory, BadNeuralOptionsNameTheirPath) {
  const std::pair<nlohmann::json, std::string> cases[] = {
      {{{"weights", "w.h5"}, {"contact_iterations", 0}},
       "steppers.momentum-gnn.contact_iterations: expected an integer in [1, 1000], got 0"},
      {{{"weights", "w.h5"}, {"contact_iterations", 2.5}},
       "steppers.momentum-gnn.contact_iterations: expected an integer, got a number 2.5"},
      {{{"weights", "w.h5"}, {"contact_spread_rings", -1}},
       "steppers.momentum-gnn.contact_spread_rings: expected an integer in [0, 20], got -1"},
      {{{"weights", "w.h5"}, {"contact_spread_rings", "2"}},
       "steppers.momentum-gnn.contact_spread_rings: expected an integer, got a string \"2\""},
      {{{"weights", "w.h5"}, {"contact_after_network", 1}},
       "steppers.momentum-gnn.contact_after_network: expected true or false"},
      {{{"weights", "w.h5"}, {"contact_compliance", true}, {"contact_iterations", 6}},
       "steppers.momentum-gnn.contact_compliance: runs one network pass: contact_iterations must be 1, not 6"},
      {{{"weights", "w.h5"}, {"contact_iteration", 3}},
       "steppers.momentum-gnn.contact_iteration: unknown option"},
  };
  expect_option_errors("momentum-gnn", cases);
}

}  // namespace
}  // namespace impulse

namespace impulse {
namespace {

// One command reads a weights file once (issue 25): every stepper built through
// the same WeightsCache shares one NetworkWeights, a different network kind or
// file is a new read, and a failed read is not remembered as a success.
TEST(StepperFactory, AWeightsCacheReadsEachFileOnce) {
  const std::string solid = std::string(IMPULSE_ASSETS_DIR) + "/weights/momentum_gnn_solid.h5";
  const std::string mgn = std::string(IMPULSE_ASSETS_DIR) + "/weights/mgn_solid.h5";
  WeightsCache cache;
  for (int refine : {0, 1, 2})
    make_stepper("momentum-gnn", {{"weights", solid}, {"refine_iterations", refine}}, "steppers.momentum-gnn", &cache);
  EXPECT_EQ(cache.reads(), 1) << "three settings of one family, one read";
  EXPECT_EQ(cache.get(solid, NetworkKind::MomentumGnn).get(), cache.get(solid, NetworkKind::MomentumGnn).get());
  make_stepper("mgn", {{"weights", mgn}}, "steppers.mgn", &cache);
  make_stepper("mgn-vp", {{"weights", mgn}}, "steppers.mgn-vp", &cache);
  EXPECT_EQ(cache.reads(), 2) << "mgn and mgn-vp share the MeshGraphNets file";
  EXPECT_THROW(make_stepper("mgn", {{"weights", solid}}, "steppers.mgn", &cache), StepperConfigError)
      << "MomentumGNN weights are not MeshGraphNets weights";
  EXPECT_THROW(make_stepper("mgn", {{"weights", solid}}, "steppers.mgn", &cache), StepperConfigError)
      << "and the failure was not cached as weights";
  EXPECT_EQ(cache.reads(), 4);
}

// Checking a scene's options reads no weights, but still finds a missing file.
TEST(StepperFactory, ValidatingOptionsChecksTheWeightsFileExists) {
  EXPECT_NO_THROW(validate_stepper_options("momentum-gnn", {{"refine_iterations", 1}}, "steppers.momentum-gnn"));
  try {
    validate_stepper_options("mgn", {{"weights", "/nonexistent/w.h5"}}, "steppers.mgn");
    FAIL();
  } catch (const StepperConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("steppers.mgn.weights: /nonexistent/w.h5: no such weights file"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace impulse
