// The stability suite (docs/robustness.md): every scene in tests/hard_cases/
// runs through every stepper that applies, end to end through `impulse run`,
// and the files it writes are checked.
//
//   ie                  exit 0; every written number finite; the energy
//                       E = kinetic + elastic + gravity never above its initial
//                       value (these scenes have no driven pins or moving
//                       colliders, so external forces do no work); Newton
//                       within its cap, or the steps where it was not named on
//                       stderr.
//   ie-constrained and  exit 0, or a clean stop (exit 3 naming the step and the
//   the networks        reason); never a non-finite number in a file. Their
//                       energy is reported, not bounded: the networks are
//                       approximations, and ie-constrained forces each body's
//                       momentum to the momentum step's, whose contact
//                       impulse is an estimate (docs/robustness.md).
//
// The short build runs each case for a few steps (CI); the full build
// (IMPULSE_HARD_CASES_FULL, `ctest -L hard_cases`) runs the scenes' own lengths,
// 10,000 steps for long_rollout. With IMPULSE_HARD_CASES_TABLE=FILE every case
// appends its row of the docs/robustness.md table to FILE.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "io/trajectory_file.hpp"
#include "tests/support/cli_runner.hpp"
#include "tests/support/temp_files.hpp"

namespace impulse::testing {
namespace {

const std::string kImpulse = IMPULSE_BIN;
const std::filesystem::path kCases = IMPULSE_HARD_CASES_DIR;
#ifdef IMPULSE_HARD_CASES_FULL
constexpr bool kFull = true;
#else
constexpr bool kFull = false;
#endif

/// Relative slack on the energy bound: Newton stops at a tolerance, not at the exact minimum.
constexpr double kEnergySlack = 1e-3;

struct HardCase {
  std::string scene;
  std::string stepper;
  int short_steps;  ///< steps in the short (CI) build
};

bool has_colliders(const std::string& scene) {
  std::ifstream in(kCases / (scene + ".json"));
  const nlohmann::json j = nlohmann::json::parse(in);
  return j.contains("colliders") && !j["colliders"].empty();
}

std::vector<HardCase> all_cases() {
  const std::vector<std::pair<std::string, int>> scenes{
      {"inverted_start", 10}, {"squashed_10pct", 10},     {"stretched_3x", 10},
      {"nearly_incompressible", 8}, {"stiff_material", 10}, {"large_step", 5},
      {"impact_20ms", 40},    {"cloth_folded_flat", 10}, {"sliver_elements", 10},
      {"long_rollout", 300}};
  std::vector<HardCase> out;
  for (const auto& [scene, steps] : scenes) {
    std::vector<std::string> steppers{"ie", "momentum-gnn", "mgn", "mgn-vp"};
    // The interior-point reference applies where there is contact to constrain.
    if (has_colliders(scene)) steppers.insert(steppers.begin() + 1, "ie-constrained");
    for (const auto& s : steppers) out.push_back({scene, s, s == "ie-constrained" ? std::min(steps, 5) : steps});
  }
  return out;
}

/// diagnostics.csv as columns.
std::map<std::string, std::vector<double>> read_csv(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> names;
  std::stringstream header(line);
  for (std::string n; std::getline(header, n, ',');) names.push_back(n);
  std::map<std::string, std::vector<double>> columns;
  while (std::getline(in, line)) {
    std::stringstream row(line);
    std::string cell;
    for (size_t c = 0; c < names.size() && std::getline(row, cell, ','); ++c)
      columns[names[c]].push_back(std::strtod(cell.c_str(), nullptr));
  }
  return columns;
}

struct Outcome {
  std::string completed;
  double energy_ratio = 0.0;
  double max_penetration = 0.0;
  double mean_iterations = 0.0;
  int max_iterations = 0;
  std::vector<long> unconverged;
};

/// max_t (E(t) - G_low) / (E(0) - G_low) with G_low the lowest gravitational
/// energy of the run, so that the ratio does not depend on where y = 0 is.
double energy_ratio(const std::map<std::string, std::vector<double>>& d) {
  const auto &k = d.at("kinetic"), &e = d.at("elastic"), &g = d.at("gravity");
  const double g_low = *std::min_element(g.begin(), g.end());
  const double e0 = k[0] + e[0] + g[0] - g_low;
  double worst = 0.0;
  for (size_t i = 0; i < k.size(); ++i) worst = std::max(worst, (k[i] + e[i] + g[i] - g_low) / e0);
  return worst;
}

void append_row(const HardCase& c, const Outcome& o, bool has_iterations) {
  const char* path = std::getenv("IMPULSE_HARD_CASES_TABLE");
  if (!path) return;
  std::ofstream out(path, std::ios::app);
  char buf[512];
  if (!has_iterations)
    std::snprintf(buf, sizeof(buf), "| %s | %s | %s | %.4g | %.2f | - | - |\n", c.scene.c_str(),
                  c.stepper.c_str(), o.completed.c_str(), o.energy_ratio, 1e3 * o.max_penetration);
  else
    std::snprintf(buf, sizeof(buf), "| %s | %s | %s | %.6f | %.2f | %.2f / %d | %zu |\n", c.scene.c_str(),
                  c.stepper.c_str(), o.completed.c_str(), o.energy_ratio, 1e3 * o.max_penetration,
                  o.mean_iterations, o.max_iterations, o.unconverged.size());
  out << buf;
}

class HardCases : public ::testing::TestWithParam<HardCase> {};

TEST_P(HardCases, RunsCleanly) {
  const HardCase& c = GetParam();
  const bool reference = c.stepper == "ie", network = !reference && c.stepper != "ie-constrained";
  const auto dir = fresh_directory(c.scene + "_" + c.stepper);
  std::string args = "run " + (kCases / (c.scene + ".json")).string() + " --stepper " + c.stepper +
                     " --out " + dir.string() + " --quiet";
  if (!kFull) args += " --steps " + std::to_string(c.short_steps);
  const CliResult r = run_cli(kImpulse, args);
  std::printf("%s\n", r.output.c_str());

  Outcome o;
  if (!reference) {
    ASSERT_TRUE(r.code == 0 || r.code == 3) << "exit " << r.code << ":\n" << r.output;
    if (r.code == 3) {
      EXPECT_NE(r.output.find("simulation failed at step"), std::string::npos) << r.output;
      const size_t at = r.output.find("failed at step");
      o.completed = "stopped at step " + r.output.substr(at + 15, r.output.find(' ', at + 15) - at - 15);
    }
  } else {
    ASSERT_EQ(r.code, 0) << r.output;
  }

  // Every number written is finite.
  const Trajectory t = read_trajectory(dir / "trajectory.h5");
  ASSERT_FALSE(t.positions.empty());
  for (size_t f = 0; f < t.positions.size(); ++f) {
    ASSERT_TRUE(t.positions[f].allFinite()) << "frame " << f;
    ASSERT_TRUE(t.velocities[f].allFinite()) << "frame " << f;
  }
  const auto d = read_csv(dir / "diagnostics.csv");
  for (const auto& [name, column] : d)
    for (size_t i = 0; i < column.size(); ++i) ASSERT_TRUE(std::isfinite(column[i])) << name << " row " << i;
  const size_t rows = d.at("step").size();
  if (o.completed.empty()) o.completed = std::to_string(rows - 1) + " steps";

  o.energy_ratio = energy_ratio(d);
  o.max_penetration = *std::max_element(d.at("max_penetration").begin(), d.at("max_penetration").end());
  const auto& it = d.at("iterations");
  for (size_t i = 1; i < rows; ++i) {
    o.mean_iterations += it[i] / double(rows - 1);
    o.max_iterations = std::max(o.max_iterations, int(it[i]));
    if (d.at("converged")[i] == 0.0) o.unconverged.push_back(long(d.at("step")[i]));
  }
  append_row(c, o, !network);
  if (!reference) return;

  EXPECT_LE(o.energy_ratio, 1.0 + kEnergySlack) << "the energy grew";
  if (!o.unconverged.empty()) {
    EXPECT_NE(r.output.find("without converging at step"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find(" " + std::to_string(o.unconverged[0])), std::string::npos) << r.output;
  }
}

std::string case_name(const ::testing::TestParamInfo<HardCase>& info) {
  std::string n = info.param.scene + "_" + info.param.stepper;
  std::replace(n.begin(), n.end(), '-', '_');
  return n;
}

INSTANTIATE_TEST_SUITE_P(Suite, HardCases, ::testing::ValuesIn(all_cases()), case_name);

}  // namespace
}  // namespace impulse::testing
