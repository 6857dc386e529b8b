// `impulse compare --steppers` settings and the Pareto front of speed against error.
#include <gtest/gtest.h>

#include "scenes/pareto.hpp"
#include "scenes/stepper_settings.hpp"

namespace impulse::testing {
namespace {

const std::vector<std::string> kSteppers{"ie", "ie-qn", "momentum-gnn", "mgn"};

TEST(StepperSettings, ExpandsEveryCombinationOfTheListedValues) {
  const auto s = parse_stepper_settings("ie,ie-qn:iterations=1|2|5,momentum-gnn:refine_iterations=0|2:weights=w.h5", kSteppers);
  ASSERT_EQ(s.size(), 6u);
  EXPECT_EQ(s[0].label, "ie");
  EXPECT_TRUE(s[0].options.empty());
  EXPECT_EQ(s[2].name, "ie-qn");
  EXPECT_EQ(s[2].label, "ie-qn iterations=2");
  EXPECT_EQ(s[2].options["iterations"], 2);
  EXPECT_EQ(s[5].label, "momentum-gnn refine_iterations=2 weights=w.h5");
  EXPECT_EQ(s[5].options["weights"], "w.h5");  // a bare word is a string
}

TEST(StepperSettings, ErrorsNameTheEntry) {
  const auto message = [](const std::string& list) {
    try {
      parse_stepper_settings(list, kSteppers);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("ie,verlet").find("unknown stepper 'verlet' (valid: ie, ie-qn"), std::string::npos);
  EXPECT_NE(message("ie-qn:iterations").find("'ie-qn:iterations': expected KEY=VALUE"), std::string::npos);
  EXPECT_NE(message("ie-qn:iterations=1||2").find("'iterations' has an empty value"), std::string::npos);
  EXPECT_NE(message("ie-qn:window=2:window=3").find("'window' given twice"), std::string::npos);
}

TEST(Pareto, KeepsExactlyThePointsNoOtherBeatsOnBoth) {
  //            0 fast, bad   1 dominated by 0   2 middle     3 slow, exact  4 dominated by 2  5 NaN     6 equal to 2
  const std::vector<SpeedError> p{{1, 1e-1}, {2, 2e-1}, {5, 1e-3}, {50, 1e-9}, {6, 1e-3}, {0.5, NAN}, {5, 1e-3}};
  EXPECT_EQ(pareto_front(p), (std::vector<size_t>{0, 2, 3, 6}));
  EXPECT_TRUE(pareto_front({}).empty());
  EXPECT_EQ(pareto_front({{3, INFINITY}, {4, 1}}), (std::vector<size_t>{1}));
}

}  // namespace
}  // namespace impulse::testing
