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
      {{{"tolerance", -1}}, "steppers.ie.tolerance: expected a positive number"},
      {{{"max_iterations", 2.5}}, "steppers.ie.max_iterations: expected a positive integer"},
      {{{"projection", "sometimes"}}, "steppers.ie.projection: expected"},
      {{{"tolerence", 1e-3}}, "steppers.ie.tolerence: unknown option"},
  };
  expect_option_errors("ie", cases);
}

TEST(StepperFactory, BadNeuralOptionsNameTheirPath) {
  const std::pair<nlohmann::json, std::string> cases[] = {
      {{{"weights", "w.h5"}, {"contact_iterations", 0}},
       "steppers.momentum-gnn.contact_iterations: expected an integer from 1 to 1000, got 0"},
      {{{"weights", "w.h5"}, {"contact_iterations", 2.5}},
       "steppers.momentum-gnn.contact_iterations: expected an integer from 1 to 1000"},
      {{{"weights", "w.h5"}, {"contact_spread_rings", -1}},
       "steppers.momentum-gnn.contact_spread_rings: expected an integer from 0 to 20, got -1"},
      {{{"weights", "w.h5"}, {"contact_spread_rings", "2"}},
       "steppers.momentum-gnn.contact_spread_rings: expected an integer from 0 to 20"},
      {{{"weights", "w.h5"}, {"contact_after_network", 1}},
       "steppers.momentum-gnn.contact_after_network: expected true or false"},
      {{{"weights", "w.h5"}, {"contact_iteration", 3}},
       "steppers.momentum-gnn.contact_iteration: unknown option"},
  };
  expect_option_errors("momentum-gnn", cases);
}

}  // namespace
}  // namespace impulse
