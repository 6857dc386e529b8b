// `impulse compare --steppers` settings and the Pareto front of speed against error.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include "eval/comparison.hpp"
#include "eval/pareto.hpp"
#include "scene_format/stepper_settings.hpp"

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

TEST(GapSamples, AreVisitedCoarseToFineAndEachExactlyOnce) {
  EXPECT_EQ(coarse_to_fine(9), (std::vector<int>{0, 8, 4, 2, 6, 1, 3, 5, 7}));
  EXPECT_EQ(coarse_to_fine(1), std::vector<int>{0});
  EXPECT_TRUE(coarse_to_fine(0).empty());
  for (int n : {2, 3, 7, 20, 33}) {
    std::vector<int> order = coarse_to_fine(n);
    ASSERT_EQ(int(order.size()), n);
    EXPECT_EQ(order[0], 0);
    EXPECT_EQ(order[1], n - 1);
    std::sort(order.begin(), order.end());
    for (int i = 0; i < n; ++i) EXPECT_EQ(order[i], i) << "n = " << n;
  }
}

TEST(GapSamples, ABudgetStopsTheGapSolvesAndCountsWhatItSkipped) {
  const BuiltScene scene =
      load_scene(std::filesystem::path(IMPULSE_PAPER_SCENES_DIR) / "../examples/spinning_cube.json");
  const std::vector<StepperSetting> settings{{"ie-qn iterations=1", "ie-qn", {{"iterations", 1}}}};
  ComparisonOptions options;
  options.steps = 10;
  options.gap_samples = 8;
  options.converged_reference = false;
  Rollout reference;
  ConvergedReference converged;
  options.gap_budget_seconds = 0;  // no limit
  const auto all = compare_steppers(scene, settings, options, &reference, &converged);
  EXPECT_EQ(int(all[0].gap.size()), 8);
  EXPECT_EQ(all[0].gap_skipped_budget, 0);
  EXPECT_GT(all[0].gap_seconds, 0.0);
  options.gap_budget_seconds = 1e-9;  // spent by the first solve
  const auto cut = compare_steppers(scene, settings, options, &reference, &converged);
  EXPECT_EQ(int(cut[0].gap.size()), 1);
  EXPECT_EQ(cut[0].gap_skipped_budget, 7);
  EXPECT_EQ(cut[0].summary["optimality_gap"]["skipped_budget"], 7);
  ASSERT_EQ(cut[0].gap.size(), 1u);
  EXPECT_EQ(cut[0].gap[0], all[0].gap[0]) << "the first sample visited is the first step";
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
