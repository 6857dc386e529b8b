// Dataset generation: determinism, shards, resume after a kill, frames that
// are implicit-Euler solutions, and bad configs.
#include <csignal>
#include <thread>

#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include "datagen/dataset_generator.hpp"
#include "datagen/rest_mesh_jitter.hpp"
#include "io/dataset_file.hpp"
#include "io/json_reader.hpp"
#include "sim/implicit_euler_stepper.hpp"
#include "tests/support/temp_files.hpp"

namespace impulse::testing {
namespace {

const std::string kImpulse = IMPULSE_BIN;

nlohmann::json tiny(const std::string& kind, int trajectories, int steps) {
  nlohmann::json c = {{"kind", kind},        {"trajectories", trajectories}, {"seed", 5},
                      {"dt", 0.02},          {"steps", steps},               {"record_every", 1},
                      {"size_x", {0.1, 0.2}}, {"size_z", {0.1, 0.2}},        {"resolution", {0.05, 0.08}},
                      {"ie_tolerance", 1e-8}};
  if (kind == "solid") c["size_y"] = {0.1, 0.2};
  return c;
}

int run(const std::string& args) {
  const int status = std::system((kImpulse + " " + args + " > /dev/null 2>&1").c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

void expect_same(const Dataset& a, const Dataset& b) {
  ASSERT_EQ(a.trajectories.size(), b.trajectories.size());
  for (size_t k = 0; k < a.trajectories.size(); ++k) {
    const auto &p = a.trajectories[k], &q = b.trajectories[k];
    EXPECT_EQ(p.index, q.index);
    EXPECT_EQ(p.rest, q.rest);
    EXPECT_EQ(p.tets, q.tets);
    EXPECT_EQ(p.triangles, q.triangles);
    EXPECT_EQ(p.pins, q.pins);
    ASSERT_EQ(p.x.size(), q.x.size());
    for (size_t f = 0; f < p.x.size(); ++f) {
      EXPECT_EQ(p.x[f], q.x[f]) << "trajectory " << p.index << " frame " << f;
      EXPECT_EQ(p.v[f], q.v[f]);
    }
  }
}

TEST(Datasets, SameConfigAndSeedGiveIdenticalArrays) {
  for (const char* kind : {"solid", "cloth", "pinned_cloth"}) {
    SCOPED_TRACE(kind);
    const DatasetConfig c = parse_dataset_config(tiny(kind, 2, 4), "tiny.json");
    const DatasetTrajectory a = generate_trajectory(c, 1), b = generate_trajectory(c, 1);
    EXPECT_EQ(a.rest, b.rest);
    ASSERT_EQ(a.x.size(), 5u);
    for (size_t f = 0; f < a.x.size(); ++f) EXPECT_EQ(a.x[f], b.x[f]);
    EXPECT_GT((a.x.back() - a.x.front()).norm(), 0.0) << "the body moves";
    const DatasetTrajectory other = generate_trajectory(c, 0);
    EXPECT_TRUE(other.rest.rows() != a.rest.rows() || other.rest != a.rest) << "trajectories differ";
    if (std::string(kind) == "pinned_cloth") {
      EXPECT_FALSE(a.pins.empty());
      EXPECT_LE(a.gravity.norm(), 20.0);
      for (int p : a.pins) EXPECT_EQ((a.x.back().row(p) - a.rest.row(p)).norm(), 0.0);
    }
  }
}

TEST(Datasets, RecordedFramesAreImplicitEulerSolutions) {
  for (const char* kind : {"solid", "cloth", "pinned_cloth"}) {
    SCOPED_TRACE(kind);
    const DatasetConfig c = parse_dataset_config(tiny(kind, 1, 5), "tiny.json");
    const DatasetTrajectory t = generate_trajectory(c, 0);
    const Model m = model_of(t);
    const size_t f = 3;  // any frame with a successor (record_every = 1)
    State s{t.times[f], t.x[f], t.v[f]}, next;
    NewtonOptions o;
    o.tolerance = 1e-10;
    ImplicitEulerStepper ie(o);
    ie.step(m, s, &next);
    const double motion = (t.x[f + 1] - t.x[f]).norm();
    ASSERT_GT(motion, 0.0);
    EXPECT_LT((next.x - t.x[f + 1]).norm(), 1e-4 * motion);
    EXPECT_NEAR(next.t, t.times[f + 1], 1e-12);
  }
}

// Edge pins: every pinned vertex lies on one side of the sheet, they span the
// requested part of that side, and the sheet hangs from them under the force
// (it swings away from its flat start while the pins stay put).
TEST(Datasets, EdgePinsHoldAWholeSideOfTheSheet) {
  auto json = tiny("pinned_cloth", 4, 6);
  json["pin_placement"] = "edge";
  json["pin_edge_fraction"] = {0.5, 0.5};
  json["force_magnitude"] = {9.81, 9.81};
  json["size_x"] = {0.4, 0.4};
  json["size_z"] = {0.4, 0.4};
  const DatasetConfig c = parse_dataset_config(json, "tiny.json");
  for (int k = 0; k < 4; ++k) {
    SCOPED_TRACE(k);
    const DatasetTrajectory t = generate_trajectory(c, k);
    ASSERT_GE(t.pins.size(), 2u);
    const int side = t.sample["pinned_edge"]["side"], across = side < 2 ? 0 : 2, along = 2 - across;
    const double extreme = side % 2 == 0 ? t.rest.col(across).minCoeff() : t.rest.col(across).maxCoeff();
    double lo = 1e300, hi = -1e300;
    for (int p : t.pins) {
      EXPECT_NEAR(t.rest(p, across), extreme, 1e-9) << "vertex " << p << " is on the side";
      lo = std::min(lo, t.rest(p, along));
      hi = std::max(hi, t.rest(p, along));
      EXPECT_EQ((t.x.back().row(p) - t.rest.row(p)).norm(), 0.0);
    }
    EXPECT_LE(hi - lo, 0.5 * 0.4 + 1e-9);
    EXPECT_GE(hi - lo, 0.5 * 0.4 - 2 * 0.08) << "the pins span half the side, to within an edge";
    EXPECT_GT((t.x.back() - t.x.front()).rowwise().norm().maxCoeff(), 1e-3) << "the sheet moves";
  }
}

// Solids dropped onto the ground plane: the ground stops the fall (without it
// the body would free-fall 0.44 m below y = 0), the frames are IE solutions
// with the ground's contact and friction, and the ground survives the file.
TEST(Datasets, GroundedSolidsLandOnTheGroundAndKeepItInTheFile) {
  auto json = tiny("solid", 1, 15);
  json["gravity"] = {0, -9.81, 0};
  json["ground"] = {{"drop_height", {0.02, 0.03}}, {"friction", {0.2, 0.4}}, {"stiffness", 1e6}, {"thickness", 0.005}};
  const DatasetConfig c = parse_dataset_config(json, "tiny.json");
  const DatasetTrajectory t = generate_trajectory(c, 0);
  ASSERT_TRUE(t.ground.has_value());
  EXPECT_GE(t.ground->friction, 0.2);
  EXPECT_LE(t.ground->friction, 0.4);
  const double start_gap = t.x.front().col(1).minCoeff();
  EXPECT_GE(start_gap, 0.02);
  EXPECT_LE(start_gap, 0.03);
  double lowest = 1e300;
  for (const Positions& x : t.x) lowest = std::min(lowest, x.col(1).minCoeff());
  EXPECT_LT(lowest, 0.005) << "the body reaches the ground";
  EXPECT_GT(lowest, -0.005) << "and does not sink deeper than the contact thickness";

  const Model m = model_of(t);
  ASSERT_NE(m.contact(), nullptr);
  const size_t f = 12;  // after the impact
  State s{t.times[f], t.x[f], t.v[f]}, next;
  NewtonOptions o;
  o.tolerance = 1e-10;
  ImplicitEulerStepper ie(o);
  ie.step(m, s, &next);
  EXPECT_LT((next.x - t.x[f + 1]).norm(), 1e-4 * (t.x[f + 1] - t.x[f]).norm() + 1e-12);

  const auto dir = fresh_directory();
  write_trajectory_part(dir / "part.h5", t);
  const Dataset back = read_dataset(dir / "part.h5");
  ASSERT_EQ(back.trajectories.size(), 1u);
  ASSERT_TRUE(back.trajectories[0].ground.has_value());
  EXPECT_EQ(back.trajectories[0].ground->friction, t.ground->friction);
  EXPECT_EQ(back.trajectories[0].ground->stiffness, 1e6);
  EXPECT_EQ(back.trajectories[0].ground->thickness, 0.005);
  // A dataset without a ground reads back without one.
  const DatasetTrajectory free = generate_trajectory(parse_dataset_config(tiny("solid", 1, 1), "tiny.json"), 0);
  write_trajectory_part(dir / "free.h5", free);
  EXPECT_FALSE(read_dataset(dir / "free.h5").trajectories[0].ground.has_value());
  EXPECT_EQ(model_of(free).contact(), nullptr);
}

TEST(Datasets, ShardsMergeIntoTheUnshardedDataset) {
  const auto dir = fresh_directory();
  const auto cfg = write_file(dir / "solid.json", tiny("solid", 3, 3).dump());
  ASSERT_EQ(run("dataset " + cfg.string() + " --out " + (dir / "all.h5").string() + " --quiet"), 0);
  ASSERT_EQ(run("dataset " + cfg.string() + " --shard 0/2 --out " + (dir / "s0.h5").string() + " --quiet"), 0);
  ASSERT_EQ(run("dataset " + cfg.string() + " --shard 1/2 --out " + (dir / "s1.h5").string() + " --quiet"), 0);
  EXPECT_EQ(read_dataset(dir / "s0.h5").trajectories.size(), 2u);
  EXPECT_EQ(read_dataset(dir / "s1.h5").trajectories.size(), 1u);
  ASSERT_EQ(run("dataset merge --out " + (dir / "merged.h5").string() + " " + (dir / "s1.h5").string() + " " +
                (dir / "s0.h5").string()),
            0);
  expect_same(read_dataset(dir / "all.h5"), read_dataset(dir / "merged.h5"));
  // Merging a shard twice is an error.
  EXPECT_EQ(run("dataset merge --out " + (dir / "twice.h5").string() + " " + (dir / "s0.h5").string() + " " +
                (dir / "s0.h5").string()),
            2);
  // The output is never overwritten without --force.
  EXPECT_EQ(run("dataset " + cfg.string() + " --out " + (dir / "all.h5").string() + " --quiet"), 2);
}

TEST(Datasets, ResumeAfterAKillLosesAndDuplicatesNothing) {
  const auto dir = fresh_directory();
  const auto cfg = write_file(dir / "cloth.json", tiny("cloth", 4, 25).dump());
  ASSERT_EQ(run("dataset " + cfg.string() + " --out " + (dir / "reference.h5").string() + " --quiet"), 0);
  const auto out = dir / "killed.h5";
  const std::filesystem::path parts = out.string() + ".parts";
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    freopen("/dev/null", "w", stdout);
    freopen("/dev/null", "w", stderr);
    execl(kImpulse.c_str(), kImpulse.c_str(), "dataset", cfg.c_str(), "--out", out.c_str(), "--quiet",
          static_cast<char*>(nullptr));
    _exit(127);
  }
  // Kill it once at least one trajectory is finished and the next is under way.
  bool killed = false;
  for (int i = 0; i < 1200 && !killed; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(25));
    int finished = 0;
    std::error_code ec;
    if (std::filesystem::exists(parts, ec))
      for (const auto& e : std::filesystem::directory_iterator(parts, ec))
        finished += e.path().extension() == ".h5";
    if (finished >= 1 && finished < 4) {
      kill(pid, SIGKILL);
      killed = true;
    }
  }
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(killed) << "the run finished before it could be killed";
  EXPECT_FALSE(std::filesystem::exists(out));
  // Every finished trajectory reads back intact.
  for (const auto& e : std::filesystem::directory_iterator(parts))
    if (e.path().extension() == ".h5") {
      EXPECT_NO_THROW(read_dataset(e.path())) << e.path();
    }
  // Without --resume the leftover run is not silently discarded.
  EXPECT_EQ(run("dataset " + cfg.string() + " --out " + out.string() + " --quiet"), 2);
  ASSERT_EQ(run("dataset " + cfg.string() + " --out " + out.string() + " --resume --quiet"), 0);
  EXPECT_FALSE(std::filesystem::exists(parts));
  expect_same(read_dataset(dir / "reference.h5"), read_dataset(out));
}

/// Positions of rest points under the least-squares affine map x ~ A X + b, and
/// how far the actual points are from it (RMS, m).
double affine_fit_residual(const Positions& rest, const Positions& x) {
  Eigen::MatrixXd X(rest.rows(), 4);
  X << rest, Eigen::VectorXd::Ones(rest.rows());
  // Normal equations with a fixed-size 4x4 solve: a dynamic-size Eigen
  // decomposition instantiated here would interpose the same-named one that
  // libgmsh exports (built with other Eigen flags) and crash Gmsh's mesher.
  const Eigen::Matrix4d XtX = X.transpose() * X;
  const Eigen::Matrix<double, 4, 3> coefficients = XtX.ldlt().solve(X.transpose() * x);
  return std::sqrt((X * coefficients - x).squaredNorm() / double(x.rows()));
}

double smallest_tet_volume(const Positions& x, const TetList& tets) {
  double lo = 1e300;
  for (int e = 0; e < tets.rows(); ++e) {
    const Vec3 a = x.row(tets(e, 0)), b = x.row(tets(e, 1)), c = x.row(tets(e, 2)), d = x.row(tets(e, 3));
    lo = std::min(lo, (b - a).cross(c - a).dot(d - a) / 6.0);
  }
  return lo;
}

TEST(Datasets, TwistedAndBentSolidsStartNonAffinelyDeformedAndUninverted) {
  auto json = tiny("solid", 1, 2);
  json["size_z"] = {0.3, 0.4};  // the longest axis: z
  json["max_speed"] = 0.0;
  json["max_spin"] = 0.0;
  json["affine_amplitude"] = 0.0;
  json["twist_angle"] = 1.5;
  json["bend_angle"] = 1.2;
  for (int index = 0; index < 4; ++index) {
    const DatasetTrajectory t = generate_trajectory(parse_dataset_config(json, "twist.json"), index);
    ASSERT_TRUE(t.sample.contains("twist") && t.sample.contains("bend")) << t.sample.dump();
    EXPECT_EQ(t.sample["twist"]["axis"], 2) << "about the longest axis";
    EXPECT_EQ(t.sample["bend"]["direction"], 2);
    const double length = t.rest.col(2).maxCoeff() - t.rest.col(2).minCoeff();
    EXPECT_LE(std::abs(t.sample["twist"]["rate"].get<double>()) * length, 1.5 + 1e-12);
    EXPECT_GT(affine_fit_residual(t.rest, t.x.front()), 1e-3 * length)
        << "trajectory " << index << ": a twist and a bend are not affine";
    EXPECT_GT(smallest_tet_volume(t.x.front(), t.tets), 0.0) << "trajectory " << index << " starts inverted";
  }
  // Off (the default), they draw nothing: every existing dataset keeps its trajectories.
  auto off = tiny("solid", 1, 2);
  off["affine_amplitude"] = 0.3;
  auto explicit_off = off;
  explicit_off["twist_angle"] = 0.0;
  explicit_off["bend_angle"] = 0.0;
  explicit_off["rest_jitter"] = 0.0;
  const DatasetTrajectory a = generate_trajectory(parse_dataset_config(off, "a.json"), 1);
  const DatasetTrajectory b = generate_trajectory(parse_dataset_config(explicit_off, "b.json"), 1);
  EXPECT_EQ(a.x.front(), b.x.front());
  EXPECT_EQ(a.v.front(), b.v.front());
  EXPECT_FALSE(a.sample.contains("twist"));
}

TEST(Datasets, MeanRatioQualityIsOneForTheRegularTetZeroWhenFlatAndNegativeWhenInverted) {
  const Vec3 a(1, 1, 1), b(1, -1, -1), c(-1, 1, -1), d(-1, -1, 1);  // a regular tet; (a, c, b, d) is positively oriented
  EXPECT_NEAR(tet_mean_ratio_quality(a, c, b, d), 1.0, 1e-12);
  EXPECT_NEAR(tet_mean_ratio_quality(a, b, c, d), -1.0, 1e-12) << "two corners swapped: inverted";
  EXPECT_NEAR(tet_mean_ratio_quality(a, b, c, (a + b + c) / 3.0), 0.0, 1e-12) << "d in abc's plane";
  const double sliver = tet_mean_ratio_quality(Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0.5, 1, 0), Vec3(0.5, 0.5, 0.05));
  EXPECT_GT(sliver, 0.0);
  EXPECT_LT(sliver, 0.2);
}

double worst_rest_quality(const DatasetTrajectory& t) {
  double worst = 1.0;
  for (int k = 0; k < t.tets.rows(); ++k) {
    const auto p = [&](int i) { return Vec3(t.rest.row(t.tets(k, i)).transpose()); };
    worst = std::min(worst, tet_mean_ratio_quality(p(0), p(1), p(2), p(3)));
  }
  return worst;
}

TEST(Datasets, JitteredRestMeshesHaveSliversAboveTheQualityFloorAndTheSameTets) {
  auto plain = tiny("solid", 1, 2);
  plain["resolution"] = {0.03, 0.04};
  auto jittered = plain;
  jittered["rest_jitter"] = 0.35;
  jittered["rest_jitter_min_quality"] = 0.05;
  for (int index = 0; index < 3; ++index) {
    const DatasetTrajectory p = generate_trajectory(parse_dataset_config(plain, "plain.json"), index);
    const DatasetTrajectory j = generate_trajectory(parse_dataset_config(jittered, "jittered.json"), index);
    ASSERT_EQ(p.tets, j.tets) << "the jitter moves vertices, not the connectivity";
    EXPECT_GT(j.sample["rest_jitter_moved"].get<int>(), j.rest.rows() / 2) << j.sample.dump();
    EXPECT_GT(worst_rest_quality(p), 0.25) << "trajectory " << index << ": Gmsh's optimized box";
    EXPECT_LT(worst_rest_quality(j), 0.2) << "trajectory " << index << ": the jitter made no sliver";
    EXPECT_GE(worst_rest_quality(j), 0.05) << "trajectory " << index << ": below the floor";
    EXPECT_GT(smallest_tet_volume(j.x.front(), j.tets), 0.0) << "trajectory " << index << " starts inverted";
  }
}

TEST(Datasets, BadConfigsAreClearErrors) {
  auto expect_error = [](nlohmann::json c, const std::string& fragment) {
    try {
      parse_dataset_config(c, "bad.json");
      FAIL() << fragment;
    } catch (const SceneError& e) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
  };
  struct BadKey {
    std::string kind, key;
    nlohmann::json value;
    std::string fragment;
  };
  const std::vector<BadKey> cases = {
      {"solid", "youngs_modulus", {1e6, 1e4}, "bad.json: youngs_modulus: the range is inverted"},
      {"solid", "trajectories", 0, "trajectories: expected an integer in [1"},
      {"solid", "stiffness", 3, "stiffness: unknown key"},
      {"solid", "kind", "fluid", "kind: expected one of"},
      {"solid", "poisson_ratio", {0.3, 0.6}, "poisson_ratio: must lie in"},
      {"cloth", "ground", nlohmann::json::object(), "ground: only solid datasets can have a ground"},
      {"solid", "ground", {{"height", 1}}, "ground.height: unknown key"},
      {"solid", "ground", {{"friction", {0.5, 0.1}}}, "ground.friction: the range is inverted"},
      {"pinned_cloth", "pin_edge_fraction", 0.5, "pin_edge_fraction: applies to \"pin_placement\": \"edge\""},
      {"cloth", "twist_angle", 1.0, "twist_angle: applies to solid datasets"},
      {"cloth", "rest_jitter", 0.3, "rest_jitter: applies to solid datasets"},
      {"solid", "rest_jitter_min_quality", 0.0, "rest_jitter_min_quality"},
      {"cloth", "pin_placement", "edge", "pin_placement: applies to pinned_cloth datasets"},
  };
  for (const BadKey& b : cases) {
    auto c = tiny(b.kind, 2, 2);
    c[b.key] = b.value;
    expect_error(c, b.fragment);
  }
  auto c = tiny("pinned_cloth", 2, 2);
  c["pin_placement"] = "edge";
  c["pin_count"] = {1, 2};
  expect_error(c, "pin_count: applies to \"pin_placement\": \"vertices\"");
  EXPECT_EQ(run("dataset /nonexistent.json --out /tmp/x.h5"), 2);
}

}  // namespace
}  // namespace impulse::testing
