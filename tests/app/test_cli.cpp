// The `impulse` program end to end: a scene runs and its files read back; bad
// input exits with code 2 and writes nothing; SIGINT during a run leaves a
// readable file and a non-zero exit.
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <fstream>
#include <optional>
#include <string>
#include <thread>

#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "io/trajectory_file.hpp"
#include "tests/support/cli_runner.hpp"
#include "tests/support/temp_files.hpp"

namespace impulse::testing {
namespace {

const std::string kImpulse = IMPULSE_BIN;

using Result = CliResult;

Result run(const std::string& args) { return run_cli(kImpulse, args); }

std::string cube_scene(int steps) {
  return R"({"description": "test cube", "time": {"dt": 0.02, "steps": )" + std::to_string(steps) +
         R"(}, "gravity": [0, 0, 0],
  "bodies": [{"name": "cube", "type": "solid",
              "mesh": {"primitive": "box", "size": [0.2, 0.2, 0.2], "resolution": 0.1},
              "initial_velocity": {"linear": [1, 0, 0], "angular": [0, 2, 0]}}]})";
}

/// cube_scene with stepper options, e.g. R"("mgn": {"line_search": false})".
std::string cube_scene_with_steppers(int steps, const std::string& steppers) {
  std::string s = cube_scene(steps);
  return s.insert(s.size() - 1, R"(, "steppers": {)" + steppers + "}");
}

TEST(Cli, VersionIsTheProjectVersion) {
  const Result r = run("--version");
  EXPECT_EQ(r.code, 0);
  EXPECT_EQ(r.output, std::string(IMPULSE_EXPECTED_VERSION) + "\n");
}

TEST(Cli, RunWritesTrajectoryXdmfAndCsv) {
  const auto dir = fresh_directory();
  const auto scene = write_file(dir / "cube.json", cube_scene(12));
  const Result r = run("run " + scene.string() + " --out " + (dir / "out").string() + " --quiet");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("median ms/step"), std::string::npos);
  EXPECT_NE(r.output.find("linear momentum drift"), std::string::npos);
  const Trajectory t = read_trajectory(dir / "out/trajectory.h5");
  ASSERT_EQ(t.positions.size(), 13u);  // initial state + 12 steps
  for (const auto& x : t.positions) EXPECT_TRUE(x.allFinite());
  EXPECT_NEAR(t.times.back(), 12 * 0.02, 1e-12);
  EXPECT_GT((t.positions.back() - t.positions.front()).norm(), 0.1);  // it moved
  EXPECT_EQ(t.attributes.at("stepper"), "ie");
  EXPECT_NE(t.attributes.at("scene_json").find("test cube"), std::string::npos);
  EXPECT_TRUE(std::filesystem::exists(dir / "out/trajectory.xdmf"));
  std::ifstream csv(dir / "out/diagnostics.csv");
  std::string header, line;
  std::getline(csv, header);
  EXPECT_EQ(header.rfind("step,t,px,py,pz,Lx,Ly,Lz,com_x,com_y,com_z,kinetic,elastic,gravity,iterations", 0), 0u);
  int rows = 0;
  while (std::getline(csv, line)) ++rows;
  EXPECT_EQ(rows, 13);
  // `impulse info` summarizes it.
  const Result info = run("info " + (dir / "out/trajectory.h5").string());
  EXPECT_EQ(info.code, 0) << info.output;
  EXPECT_NE(info.output.find("frames     13"), std::string::npos) << info.output;
  // Running again into the same directory needs --force.
  const Result again = run("run " + scene.string() + " --out " + (dir / "out").string() + " --quiet");
  EXPECT_EQ(again.code, 2);
  EXPECT_NE(again.output.find("exists; pass --force"), std::string::npos);
  EXPECT_EQ(run("run " + scene.string() + " --out " + (dir / "out").string() + " --quiet --force --steps 2").code, 0);
  EXPECT_EQ(read_trajectory(dir / "out/trajectory.h5").positions.size(), 3u);
}

TEST(Cli, InvalidSceneExitsTwoAndWritesNothing) {
  const auto dir = fresh_directory();
  const auto scene = write_file(
      dir / "bad.json", R"({"bodies": [{"type": "solid", "mesh": {"primitive": "box", "resolution": 0.1},
                             "material": {"poisson_ratio": 0.5}}]})");
  const Result r = run("run " + scene.string() + " --out " + (dir / "out").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("bodies[0].material.poisson_ratio"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "out"));
  const Result v = run("validate " + scene.string());
  EXPECT_EQ(v.code, 2);
  EXPECT_NE(v.output.find("poisson_ratio"), std::string::npos);
  EXPECT_EQ(run("run " + scene.string() + " --stepper warp --out " + (dir / "o2").string()).code, 2);
  const Result unknown = run("run " + write_file(dir / "ok.json", cube_scene(1)).string() +
                             " --stepper warp --out " + (dir / "o3").string());
  EXPECT_EQ(unknown.code, 2);
  EXPECT_NE(unknown.output.find("unknown stepper 'warp' (valid: ie"), std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(dir / "o3"));
  EXPECT_EQ(run("info " + scene.string()).code, 2);
  EXPECT_EQ(run("run").code, 2);
}

TEST(Cli, AMesherModuleThatIsNotImpulsesExitsTwoNamingIt) {
  const auto dir = fresh_directory();
  const auto scene = write_file(dir / "cube.json", cube_scene(1));
  const char* other = "/lib/x86_64-linux-gnu/libm.so.6";  // loads, but is not impulse_mesher.so
  ASSERT_EQ(::setenv("IMPULSE_MESHER", other, 1), 0);
  const Result r = run("validate " + scene.string());
  ::unsetenv("IMPULSE_MESHER");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find(std::string(other) + " is from another build"), std::string::npos) << r.output;
  EXPECT_EQ(run("validate " + scene.string()).code, 0) << "impulse's own module, found without the variable";
}

TEST(Cli, ALevelSetModuleThatIsNotImpulsesExitsTwoNamingIt) {
  const std::string scene = std::string(IMPULSE_SCENES_DIR) + "/torus_mesh_collider.json";
  const char* other = "/lib/x86_64-linux-gnu/libm.so.6";  // loads, but is not impulse_level_set.so
  ASSERT_EQ(::setenv("IMPULSE_LEVEL_SET", other, 1), 0);
  const Result r = run("validate " + scene);
  ::unsetenv("IMPULSE_LEVEL_SET");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("mesh collider 'torus'"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(std::string(other) + " is from another build"), std::string::npos) << r.output;
  EXPECT_EQ(run("validate " + scene).code, 0) << "impulse's own module, found without the variable";
}

// ie-constrained's Ipopt module is loaded before the first step, so a module
// that is not impulse's is bad input (exit 2) naming it, with nothing simulated.
TEST(Cli, AnNlpSolverModuleThatIsNotImpulsesExitsTwoNamingIt) {
  const auto dir = fresh_directory();
  const auto scene = write_file(dir / "cube.json", cube_scene(2));
  const char* other = "/lib/x86_64-linux-gnu/libm.so.6";  // loads, but is not impulse_nlp_solver.so
  ASSERT_EQ(::setenv("IMPULSE_NLP_SOLVER", other, 1), 0);
  const Result r = run("run " + scene.string() + " --stepper ie-constrained --quiet --out " + (dir / "a").string());
  ::unsetenv("IMPULSE_NLP_SOLVER");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("ie-constrained: impulse's NLP solver (Ipopt) " + std::string(other) + " is from another build"),
            std::string::npos)
      << r.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "a" / "trajectory.h5")) << "nothing was simulated";
  const Result ok = run("run " + scene.string() + " --stepper ie-constrained --quiet --out " + (dir / "b").string());
  EXPECT_EQ(ok.code, 0) << "impulse's own module, found without the variable: " << ok.output;
}

TEST(Cli, ValidatePrintsWhatItWouldBuild) {
  const auto dir = fresh_directory();
  const Result r = run("validate " + write_file(dir / "cube.json", cube_scene(5)).string());
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("body 0 'cube': solid"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("energies neo_hookean"), std::string::npos);
  EXPECT_NE(r.output.find("5 steps"), std::string::npos);
}

TEST(Cli, WeightsInitInfoAndNeuralRuns) {
  const auto dir = fresh_directory();
  const auto w = dir / "gnn.h5";
  Result r = run("weights init --model momentum-gnn --body solid --latent 8 --layers 2 --seed 3 --scale 0.1 --out " + w.string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(run("weights init --model momentum-gnn --body solid --out " + w.string()).code, 2) << "no overwrite without --force";
  r = run("weights info " + w.string());
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("momentum-gnn network for solids"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("latent 8, 2 layers"), std::string::npos);
  const auto scene = write_file(dir / "cube.json", cube_scene(5));
  r = run("run " + scene.string() + " --stepper momentum-gnn --weights " + w.string() + " --out " +
          (dir / "gnn").string() + " --quiet");
  ASSERT_EQ(r.code, 0) << r.output;
  const Trajectory t = read_trajectory(dir / "gnn/trajectory.h5");
  EXPECT_EQ(t.positions.size(), 6u);
  EXPECT_EQ(t.attributes.at("stepper"), "momentum-gnn");
  // Without --weights the shipped weights (assets/weights/) are used; this
  // scene's dt is outside what they were trained on: a clear input error.
  r = run("run " + scene.string() + " --stepper momentum-gnn --out " + (dir / "x").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("dt: the scene spans [0.02, 0.02] s, outside the trained range [0.01, 0.01] s"),
            std::string::npos) << r.output;
  // Weights of the wrong kind are a clear input error too.
  r = run("run " + scene.string() + " --stepper mgn --weights " + w.string() + " --out " + (dir / "y").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("holds momentum-gnn weights, but the stepper needs mgn weights"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "y"));
}

TEST(Cli, PerFrameObjAndPlyExport) {
  const auto dir = fresh_directory();
  nlohmann::json scene = nlohmann::json::parse(cube_scene(3));
  scene["output"] = {{"obj", true}, {"ply", true}, {"every", 3}};
  const auto file = write_file(dir / "cube.json", scene.dump());
  ASSERT_EQ(run("run " + file.string() + " --out " + (dir / "o").string() + " --quiet").code, 0);
  EXPECT_TRUE(std::filesystem::exists(dir / "o/frames/frame_000001.obj"));
  EXPECT_FALSE(std::filesystem::exists(dir / "o/frames/frame_000002.obj")) << "every 3rd step: frames 0 and 1";
  const std::string obj = read_text(dir / "o/frames/frame_000001.obj");
  EXPECT_NE(obj.find("\nv "), std::string::npos);
  EXPECT_NE(obj.find("\nf "), std::string::npos);
  EXPECT_EQ(read_text(dir / "o/frames/frame_000000.ply").rfind("ply\nformat ascii 1.0", 0), 0u);
}

TEST(Cli, EveryExampleSceneValidates) {
  int scenes = 0;
  for (const auto& e : std::filesystem::directory_iterator(IMPULSE_SCENES_DIR)) {
    if (e.path().extension() != ".json") continue;
    const Result r = run("validate " + e.path().string());
    EXPECT_EQ(r.code, 0) << e.path() << "\n" << r.output;
    ++scenes;
  }
  EXPECT_GE(scenes, 10);
}

TEST(Cli, EveryPaperSceneValidates) {
  const std::vector<std::string> expected = {"armadillo", "basket", "cloth_release", "cloth_swing",
                                             "cloth_torus", "cloth_torus_star", "tennis_ball"};
  for (const auto& name : expected) {
    const auto file = std::filesystem::path(IMPULSE_SCENES_DIR).parent_path() / "paper" / (name + ".json");
    const Result r = run("validate " + file.string());
    EXPECT_EQ(r.code, 0) << file << "\n" << r.output;
  }
}

TEST(Cli, CompareWritesSummaryFiguresAndReport) {
  const auto dir = fresh_directory();
  // mgn without its line search: these random weights' steps are uphill, and
  // the search would return the momentum step, which keeps momentum.
  const auto scene = write_file(dir / "cube.json", cube_scene_with_steppers(12, R"("mgn": {"line_search": false})"));
  for (const char* kind : {"momentum-gnn", "mgn"})
    ASSERT_EQ(run(std::string("weights init --model ") + kind + " --body solid --latent 8 --layers 2 --scale 0.05 --out " +
                  (dir / (std::string(kind) + ".h5")).string()).code, 0);
  const std::string weights = "momentum-gnn=" + (dir / "momentum-gnn.h5").string() + ",mgn=" +
                              (dir / "mgn.h5").string() + ",mgn-vp=" + (dir / "mgn.h5").string();
  const Result r = run("compare " + scene.string() + " --steppers ie,momentum-gnn,mgn,mgn-vp --gap-samples 4 --weights " +
                       weights + " --out " + (dir / "cmp").string());
  ASSERT_EQ(r.code, 0) << r.output;
  const nlohmann::json s = nlohmann::json::parse(read_text(dir / "cmp/summary.json"));
  for (const char* key : {"scene", "steps", "dt", "reference"}) EXPECT_TRUE(s.contains(key)) << key;
  for (const char* name : {"ie", "momentum-gnn", "mgn", "mgn-vp"}) {
    SCOPED_TRACE(name);
    const auto& e = s["steppers"][name];
    for (const char* group : {"ms_per_step", "linear_momentum_drift", "angular_momentum_drift", "rmse_vs_reference",
                              "optimality_gap"})
      ASSERT_TRUE(e.contains(group)) << group;
    for (const auto& [group, keys] : std::vector<std::pair<std::string, std::vector<std::string>>>{
             {"ms_per_step", {"median", "min", "max"}}, {"linear_momentum_drift", {"max_abs", "max_rel"}},
             {"angular_momentum_drift", {"max_abs", "max_rel"}}, {"rmse_vs_reference", {"h1", "h50", "all"}},
             {"optimality_gap", {"median", "p90"}}})
      for (const auto& k : keys) EXPECT_TRUE(e[group][k].is_number()) << group << "." << k;
    for (const char* k : {"fps", "com_drift_max", "penetration_max"}) EXPECT_TRUE(e[k].is_number()) << k;
    EXPECT_TRUE(e["finite"].get<bool>());
  }
  // Force-free scene: MomentumGNN conserves momentum, MeshGraphNets does not.
  EXPECT_LT(s["steppers"]["momentum-gnn"]["linear_momentum_drift"]["max_rel"].get<double>(), 1e-9);
  EXPECT_LT(s["steppers"]["momentum-gnn"]["angular_momentum_drift"]["max_rel"].get<double>(), 1e-9);
  EXPECT_GT(s["steppers"]["mgn"]["linear_momentum_drift"]["max_rel"].get<double>(), 1e-9);
  for (const char* png : {"momentum.png", "com_drift.png", "error.png", "speed_error.png"}) {
    const std::string bytes = read_text(dir / "cmp" / png);
    EXPECT_EQ(bytes.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8)) << png;
    EXPECT_GT(bytes.size(), 1000u) << png;
  }
  EXPECT_NE(read_text(dir / "cmp/report.md").find("| momentum-gnn |"), std::string::npos);
  const Result bad = run("compare " + scene.string() + " --steppers ie,verlet --out " + (dir / "bad").string());
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.output.find("unknown stepper 'verlet' (valid: ie, ie-qn, momentum-gnn, mgn, mgn-vp"), std::string::npos)
      << bad.output;
}

/// path as one word for the shell that runs the test's command lines: in single
/// quotes, each ' written as '\''.
std::string shell_word(const std::filesystem::path& path) {
  std::string quoted = "'";
  for (char c : path.string()) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return quoted + "'";
}

TEST(Cli, CompareRunsFamiliesAndListsTheirParetoFronts) {
  const auto dir = fresh_directory();
  const auto scene = write_file(dir / "cube.json", cube_scene(6));
  // The report is made by a child process: a space, a quote and a `$` in the
  // output path must reach it unchanged (no shell in between).
  const std::filesystem::path out = dir / "it's a $HOME dir";
  const Result r = run("compare " + scene.string() + " --steppers 'ie,ie-qn:iterations=1|5' --no-speed-sweep "
                       "--gap-samples 3 --out " + shell_word(out));
  ASSERT_EQ(r.code, 0) << r.output;
  ASSERT_TRUE(std::filesystem::exists(out / "report.md")) << r.output;
  ASSERT_TRUE(std::filesystem::exists(out / "speed_error.png")) << r.output;
  const nlohmann::json s = nlohmann::json::parse(read_text(out / "summary.json"));
  for (const char* label : {"ie", "ie-qn iterations=1", "ie-qn iterations=5"}) {
    ASSERT_TRUE(s["steppers"].contains(label)) << label;
    EXPECT_TRUE(s["steppers"][label]["rmse_vs_converged"]["all"].is_number()) << label;
  }
  EXPECT_EQ(s["steppers"]["ie-qn iterations=5"]["family"], "ie-qn");
  EXPECT_EQ(s["steppers"]["ie-qn iterations=5"]["options"]["iterations"], 5);
  // ie is exact against itself; the 1-iteration ie-qn is the fastest: both are on that front.
  const auto& front = s["pareto"]["rmse_vs_reference_all"];
  EXPECT_NE(std::find(front.begin(), front.end(), "ie"), front.end()) << front.dump();
  EXPECT_NE(std::find(front.begin(), front.end(), "ie-qn iterations=1"), front.end()) << front.dump();
  EXPECT_TRUE(s["pareto"].contains("rmse_vs_converged_all"));
  EXPECT_EQ(s["converged_reference"]["scheme"], "implicit midpoint");
  EXPECT_GE(s["converged_reference"]["substeps"].get<int>(), 4);
  EXPECT_NE(read_text(out / "report.md").find("On the Pareto front"), std::string::npos);

  const Result bad = run("compare " + scene.string() + " --steppers 'ie,ie-qn:iterations=0' --out " +
                         (dir / "bad").string());
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.output.find("ie-qn iterations=0: steppers.ie-qn.iterations: expected an integer in [1, 100000], got 0"),
            std::string::npos)
      << bad.output;
}

// The phase split is printed for a network stepper also when its network
// skipped every pass (cloth_release's free fall), and not for ie.
TEST(Cli, ANetworkRunPrintsItsPhasesEvenWhenTheNetworkSkippedEveryPass) {
  const auto dir = fresh_directory();
  const std::string scene = std::string(IMPULSE_PAPER_SCENES_DIR) + "/cloth_release.json";
  const Result net = run("run " + scene + " --stepper momentum-gnn --steps 3 --out " + (dir / "n").string());
  ASSERT_EQ(net.code, 0) << net.output;
  EXPECT_NE(net.output.find("iterations/step     0.00"), std::string::npos) << "the network skipped: " << net.output;
  EXPECT_NE(net.output.find("network step phases ms/step (mean): momentum step"), std::string::npos) << net.output;
  const Result ie = run("run " + scene + " --stepper ie --steps 3 --out " + (dir / "i").string());
  ASSERT_EQ(ie.code, 0) << ie.output;
  EXPECT_EQ(ie.output.find("network step phases"), std::string::npos) << ie.output;
}

/// The number printed right after `label` in `text`, or -1 when the label is missing.
double number_after(const std::string& text, const std::string& label) {
  const size_t at = text.find(label);
  return at == std::string::npos ? -1.0 : std::stod(text.substr(at + label.size()));
}

// `impulse run` splits the process's CPU time at the first step and after it:
// what starting the program cost (the loader runs before main, so its user
// time is never zero), what the first step's set-up cost, and the other
// steps with their system time's share of their wall time.
TEST(Cli, ARunPrintsTheProcessTimesBeforeTheFirstStepInItAndAfterIt) {
  const auto dir = fresh_directory();
  const auto scene = write_file(dir / "cube.json", cube_scene(12));
  const Result r = run("run " + scene.string() + " --out " + (dir / "out").string() + " --quiet");
  ASSERT_EQ(r.code, 0) << r.output;
  const size_t block = r.output.find("process times       before the first step: user ");
  ASSERT_NE(block, std::string::npos) << r.output;
  const std::string times = r.output.substr(block);
  EXPECT_GT(number_after(times, "before the first step: user "), 0.0) << times;
  EXPECT_GE(number_after(times, "s, system "), 0.0) << times;
  EXPECT_GT(number_after(times, "the first step: wall "), 0.0) << times;
  const double wall = number_after(times, "the other steps: wall ");
  EXPECT_GT(wall, 0.0) << times;
  const double user = number_after(times.substr(times.find("the other steps")), "user ");
  EXPECT_GT(user, 0.0) << times;
  EXPECT_NE(times.find("% of wall)"), std::string::npos) << times;
}

TEST(Cli, HelpOnEverySubcommand) {
  for (const std::string sub : {"", "run ", "validate ", "info ", "weights ", "weights init ", "weights info ", "dataset ", "dataset merge ", "compare "}) {
    const Result r = run(sub + "--help");
    EXPECT_EQ(r.code, 0) << sub;
    EXPECT_NE(r.output.find("Usage"), std::string::npos) << sub << r.output;
  }
}

/// Starts `impulse run` on a long scene in the background.
pid_t start_long_run(const std::filesystem::path& scene, const std::filesystem::path& out) {
  const pid_t pid = fork();
  if (pid == 0) {
    freopen("/dev/null", "w", stdout);
    freopen("/dev/null", "w", stderr);
    execl(kImpulse.c_str(), kImpulse.c_str(), "run", scene.c_str(), "--out", out.c_str(), "--quiet",
          static_cast<char*>(nullptr));
    _exit(127);
  }
  return pid;
}

/// Waits until diagnostics.csv has more than `lines` lines; returns the count.
int wait_for_diagnostics(const std::filesystem::path& out, int lines) {
  int n = 0;
  for (int i = 0; i < 600 && n <= lines; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    std::ifstream csv(out / "diagnostics.csv");
    n = 0;
    for (std::string l; std::getline(csv, l);) ++n;
  }
  return n;
}

/// Every frame of the trajectory reads back finite, in step order, and there
/// are at least `at_least` of them.
void expect_intact_frames(const std::filesystem::path& file, size_t at_least) {
  const Trajectory t = read_trajectory(file);
  EXPECT_GE(t.positions.size(), at_least);
  EXPECT_LT(t.positions.size(), 100001u);
  for (size_t f = 0; f < t.positions.size(); ++f) {
    EXPECT_TRUE(t.positions[f].allFinite()) << "frame " << f;
    EXPECT_TRUE(t.velocities[f].allFinite()) << "frame " << f;
    EXPECT_EQ(t.steps[f], long(f));
  }
}

struct Interrupted {
  int lines = 0;   ///< diagnostics.csv lines (header + rows) just before the signal
  int status = 0;  ///< waitpid status
};

/// Runs a 100,000-step cube in DIR/out, sends `sig` once diagnostics.csv has
/// more than `lines` lines, and waits for the run to end.
Interrupted interrupt_long_run(const std::filesystem::path& dir, int lines, int sig) {
  const auto scene = write_file(dir / "cube.json", cube_scene(100000));
  Interrupted r;
  const pid_t pid = start_long_run(scene, dir / "out");
  if (pid < 0) return r;
  r.lines = wait_for_diagnostics(dir / "out", lines);
  kill(pid, sig);
  waitpid(pid, &r.status, 0);
  return r;
}

TEST(Cli, SigintLeavesAReadableFileWithEveryFinishedFrame) {
  const auto dir = fresh_directory();
  const auto out = dir / "out";
  const int status = interrupt_long_run(dir, 20, SIGINT).status;
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 130);
  expect_intact_frames(out / "trajectory.h5", 11);
  EXPECT_TRUE(std::filesystem::exists(out / "trajectory.xdmf"));
}

// What a run's process holds once its steps are going: its environment and
// how many of its mappings are advised onto huge pages ("hg" in smaps).
struct RunningProcess {
  std::string environment;  ///< /proc/PID/environ, NUL-separated
  int advised_mappings = 0;
  int exit_status = -1;     ///< after SIGINT; -1 unless it exited
};

RunningProcess inspect_a_running_run(const std::filesystem::path& dir) {
  RunningProcess seen;
  const auto scene = write_file(dir / "cube.json", cube_scene(100000));
  const pid_t pid = start_long_run(scene, dir / "out");
  if (pid <= 0) return seen;
  wait_for_diagnostics(dir / "out", 3);
  std::ifstream environ_file("/proc/" + std::to_string(pid) + "/environ");
  seen.environment.assign(std::istreambuf_iterator<char>(environ_file), std::istreambuf_iterator<char>());
  std::ifstream smaps("/proc/" + std::to_string(pid) + "/smaps");
  for (std::string line; std::getline(smaps, line);)
    if (line.rfind("VmFlags:", 0) == 0 && line.find(" hg") != std::string::npos) ++seen.advised_mappings;
  kill(pid, SIGINT);
  int status = 0;
  waitpid(pid, &status, 0);
  if (WIFEXITED(status)) seen.exit_status = WEXITSTATUS(status);
  return seen;
}

/// Sets GLIBC_TUNABLES (or unsets it, for nullptr) for this test's children.
class TunablesForChildren {
 public:
  explicit TunablesForChildren(const char* value) {
    if (const char* old = std::getenv("GLIBC_TUNABLES")) saved_ = old;
    value ? ::setenv("GLIBC_TUNABLES", value, 1) : ::unsetenv("GLIBC_TUNABLES");
  }
  ~TunablesForChildren() { saved_ ? ::setenv("GLIBC_TUNABLES", saved_->c_str(), 1) : ::unsetenv("GLIBC_TUNABLES"); }

 private:
  std::optional<std::string> saved_;
};

/// Whether the process's GLIBC_TUNABLES holds `setting` ("name=value"). The
/// dynamic loader parses the variable in place, ending each value with a NUL,
/// so /proc/PID/environ shows the settings after the first one as NUL-separated
/// strings of their own (the process's getenv sees a copy, whole).
bool has_tunable(const std::string& environment, const std::string& setting) {
  const size_t start = environment.find("GLIBC_TUNABLES=");
  if (start == std::string::npos) return false;
  const std::string nul(1, '\0');
  std::string rest = environment.substr(start + 15);
  for (char& c : rest)
    if (c == ':') c = '\0';
  return (nul + rest).find(nul + setting + nul) != std::string::npos;
}

// The launcher (app/launcher_main.c) runs the program with malloc's heap on
// huge pages and its blocks under 32 MiB on its heaps: the running process has
// the four tunables in its environment, and malloc's memory advised onto
// huge pages.
TEST(Cli, ARunHasItsHeapAdvisedOntoHugePages) {
  const TunablesForChildren none(nullptr);
  const RunningProcess run = inspect_a_running_run(fresh_directory());
  for (const char* setting : {"glibc.malloc.hugetlb=1", "glibc.malloc.mmap_threshold=33554432",
                              "glibc.malloc.trim_threshold=67108864", "glibc.malloc.top_pad=33554432"})
    EXPECT_TRUE(has_tunable(run.environment, setting)) << setting;
  EXPECT_GT(run.advised_mappings, 0) << "no mapping advised onto huge pages";
  EXPECT_EQ(run.exit_status, 130) << "the program started by the launcher still handles SIGINT";
}

// A tunable the user names keeps the user's value; the launcher adds the others.
TEST(Cli, TheLauncherKeepsATunableTheUserSetAndAddsTheOthers) {
  const TunablesForChildren users("glibc.malloc.mmap_threshold=1048576");
  const RunningProcess run = inspect_a_running_run(fresh_directory());
  EXPECT_TRUE(has_tunable(run.environment, "glibc.malloc.mmap_threshold=1048576"));
  EXPECT_FALSE(has_tunable(run.environment, "glibc.malloc.mmap_threshold=33554432"));
  EXPECT_TRUE(has_tunable(run.environment, "glibc.malloc.hugetlb=1"));
  EXPECT_TRUE(has_tunable(run.environment, "glibc.malloc.trim_threshold=67108864"));
  EXPECT_TRUE(has_tunable(run.environment, "glibc.malloc.top_pad=33554432"));
  EXPECT_EQ(run.exit_status, 130);
}

// A network that blows up (decoder outputs scaled by 1e37) stops cleanly: exit
// 3 naming the step and the reason, and every frame written before it finite.
TEST(Cli, ANetworkThatBlowsUpStopsWithExitThreeAndWritesNoNaN) {
  const auto dir = fresh_directory();
  // Without the line search, which would cut a huge but finite prediction back
  // to the momentum step (a non-finite one it leaves for this check).
  const auto scene = write_file(dir / "cube.json", cube_scene_with_steppers(3000, R"("mgn": {"line_search": false})"));
  const auto weights = dir / "exploding.h5";
  ASSERT_EQ(run("weights init --model mgn --body solid --latent 4 --layers 1 --scale 1e37 --out " +
                weights.string()).code, 0);
  const Result r = run("run " + scene.string() + " --stepper mgn --weights " + weights.string() + " --out " +
                       (dir / "out").string() + " --quiet");
  ASSERT_EQ(r.code, 3) << r.output;
  EXPECT_NE(r.output.find("simulation failed at step"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("non-finite position"), std::string::npos) << r.output;
  const Trajectory t = read_trajectory(dir / "out/trajectory.h5");
  ASSERT_GT(t.positions.size(), 1u);
  EXPECT_LT(t.positions.size(), 3001u);
  for (size_t f = 0; f < t.positions.size(); ++f) {
    EXPECT_TRUE(t.positions[f].allFinite()) << "frame " << f;
    EXPECT_TRUE(t.velocities[f].allFinite()) << "frame " << f;
  }
  for (const auto& [name, column] : t.diagnostics)
    for (double value : column) EXPECT_TRUE(std::isfinite(value)) << name;
}

// SIGKILL cannot be caught: what is on disk must already be readable. The
// trajectory is written in HDF5 SWMR mode and flushed after every frame, and
// diagnostics.csv is flushed after every row, which precedes its frame; so
// every row but the last has its frame in the file.
TEST(Cli, SigkillLosesNoFinishedFrame) {
  const auto dir = fresh_directory();
  const auto out = dir / "out";
  const auto [lines, status] = interrupt_long_run(dir, 30, SIGKILL);
  ASSERT_TRUE(WIFSIGNALED(status));
  ASSERT_GT(lines, 30);
  // lines = header + rows; the frames of all rows but the newest were finished.
  expect_intact_frames(out / "trajectory.h5", size_t(lines - 2));
  // And `impulse info` reads the file too.
  const Result info = run("info " + (out / "trajectory.h5").string());
  EXPECT_EQ(info.code, 0) << info.output;
}

}  // namespace
}  // namespace impulse::testing
