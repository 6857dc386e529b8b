// The bad-input corpus (tests/data/bad/, listed in cases.json): malformed
// scenes, broken meshes, broken weights, datasets and trajectories. Each is run
// through the `impulse` command a user would run on it; each must exit with
// code 2 (never a crash, never the internal-error code 1), print a message that
// names what is wrong (the fragments in cases.json), and write nothing. A
// fragment given as a list is met by any one of its strings: a file that makes
// Debian's HDF5 read out of bounds gives its clean error in a release build,
// while under AddressSanitizer the child process that reads it first is
// stopped and the error says the HDF5 library crashed.
#include <sys/stat.h>

#include <algorithm>
#include <fstream>

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "tests/support/cli_runner.hpp"
#include "tests/support/temp_files.hpp"

namespace impulse::testing {
namespace {

const std::string kImpulse = IMPULSE_BIN;
const std::filesystem::path kBad = IMPULSE_BAD_INPUT_DIR;

struct BadInput {
  std::string args;  ///< with {bad} for the corpus directory and {tmp} for a fresh directory
  std::vector<std::vector<std::string>> expect;  ///< every entry must be met by one of its strings
};

std::vector<BadInput> corpus() {
  std::ifstream in(kBad / "cases.json");
  std::vector<BadInput> out;
  for (const auto& c : nlohmann::json::parse(in)) {
    BadInput b{c.at("args").get<std::string>(), {}};
    for (const auto& e : c.at("expect"))
      b.expect.push_back(e.is_array() ? e.get<std::vector<std::string>>() : std::vector<std::string>{e.get<std::string>()});
    out.push_back(b);
  }
  return out;
}

std::string replace_all(std::string s, const std::string& from, const std::string& to) {
  for (size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size()))
    s.replace(at, from.size(), to);
  return s;
}

class BadInputCorpus : public ::testing::TestWithParam<BadInput> {};

TEST_P(BadInputCorpus, IsACleanErrorThatWritesNothing) {
  const BadInput& c = GetParam();
  const auto dir = fresh_directory();
  const std::string args = replace_all(replace_all(c.args, "{bad}", kBad.string()), "{tmp}", dir.string());
  // Run from the empty directory, so that anything written by default lands there.
  const CliResult r = run_cli("cd " + dir.string() + " && " + kImpulse, args);
  EXPECT_EQ(r.code, 2) << args << "\n" << r.output;
  for (const auto& alternatives : c.expect) {
    const bool met = std::any_of(alternatives.begin(), alternatives.end(),
                                 [&](const std::string& f) { return r.output.find(f) != std::string::npos; });
    EXPECT_TRUE(met) << "missing '" << alternatives[0] << "'" << (alternatives.size() > 1 ? " (or another)" : "")
                     << " in:\n" << r.output;
  }
  EXPECT_TRUE(std::filesystem::is_empty(dir)) << args << " wrote into " << dir;
}

std::string case_name(const ::testing::TestParamInfo<BadInput>& info) {
  // "validate {bad}/scenes/wrong_type.json" -> "validate_wrong_type_json_<index>"
  std::string words = info.param.args.substr(0, info.param.args.find(' '));
  const size_t slash = info.param.args.find_last_of('/', info.param.args.find(' ', info.param.args.find("{bad}")));
  std::string file = info.param.args.substr(slash + 1, info.param.args.find(' ', slash) - slash - 1);
  std::string n = words + "_" + file + "_" + std::to_string(info.index);
  for (char& ch : n)
    if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
  return n;
}

INSTANTIATE_TEST_SUITE_P(Corpus, BadInputCorpus, ::testing::ValuesIn(corpus()), case_name);

// A FIFO cannot live in the corpus (git stores none), so it is made here. Opening
// one for reading blocks until a writer comes: each command must refuse it by
// what it is, before opening it (`timeout` turns a hang into exit 124).
TEST(BadInputSpecialFiles, AFifoIsRefusedAsNotARegularFileWithoutBlocking) {
  const auto dir = fresh_directory();
  const auto fifo = dir / "pipe";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  const auto scene = dir / "scene.json";
  std::ofstream(scene) << R"({"time": {"dt": 0.01, "steps": 2}, "bodies": [{"type": "solid", "mesh": {"file": ")"
                       << fifo.string() << R"("}}]})";
  for (const std::string& args : {"validate " + fifo.string(), "validate " + scene.string(), "info " + fifo.string(),
                                  "weights info " + fifo.string()}) {
    const CliResult r = run_cli("timeout 30 " + kImpulse, args);
    EXPECT_EQ(r.code, 2) << args << "\n" << r.output;
    EXPECT_NE(r.output.find("pipe"), std::string::npos) << args << "\n" << r.output;
    EXPECT_NE(r.output.find("is not a regular file"), std::string::npos) << args << "\n" << r.output;
  }
}

}  // namespace
}  // namespace impulse::testing
