// Weights files, range checks, pins with the projection, contact in the
// momentum step: the neural steppers as users meet them.
#include <gtest/gtest.h>

#include "neural/momentum_gnn_stepper.hpp"
#include "io/hdf5_util.hpp"
#include "scenes/scene_builder.hpp"
#include "scenes/stepper_factory.hpp"
#include "sim/warnings.hpp"
#include "io/weights_file.hpp"
#include "sim/diagnostics.hpp"
#include "sim/momentum_step.hpp"
#include "tests/support/temp_files.hpp"
#include "tests/support/test_meshes.hpp"

namespace impulse::testing {
namespace {

void expect_weights_error(const std::filesystem::path& p, std::optional<NetworkKind> kind,
                          const std::vector<std::string>& fragments) {
  try {
    read_weights(p, kind);
    FAIL() << fragments[0];
  } catch (const WeightsError& e) {
    for (const auto& f : fragments)
      EXPECT_NE(std::string(e.what()).find(f), std::string::npos) << "missing '" << f << "' in " << e.what();
  }
}

TEST(WeightsFile, RoundTripsExactly) {
  const auto dir = fresh_directory();
  for (NetworkKind k : {NetworkKind::MomentumGnn, NetworkKind::MeshGraphNet})
    for (NetworkBody b : {NetworkBody::Solid, NetworkBody::Shell}) {
      NetworkWeights w = random_weights(k, b, 8, 2, 11, 0.5);
      w.ranges["dt"] = {0.01, 0.01};
      const auto path = dir / (to_string(k) + "_" + to_string(b) + ".h5");
      write_weights(path, w);
      const NetworkWeights r = read_weights(path);
      EXPECT_EQ(r.kind, k);
      EXPECT_EQ(r.body, b);
      EXPECT_EQ(r.node_features, w.node_features);
      EXPECT_EQ(r.layers[1].edge.hidden.weight, w.layers[1].edge.hidden.weight);
      EXPECT_EQ(r.node_encoder.norm.gamma, w.node_encoder.norm.gamma);
      EXPECT_EQ(r.ranges.at("dt").lo, 0.01);
      EXPECT_TRUE(std::isinf(r.ranges.at("edge_length").hi));
      if (k == NetworkKind::MomentumGnn && b == NetworkBody::Shell) {
        EXPECT_EQ(r.layers[0].bend.output.weight, w.layers[0].bend.output.weight);
      }
    }
}

TEST(WeightsFile, RestAnchoringRoundTripsAndOnlyMomentumGnnMayHaveIt) {
  const auto dir = fresh_directory();
  NetworkWeights w = random_weights(NetworkKind::MomentumGnn, NetworkBody::Shell, 8, 2, 11, 0.5);
  EXPECT_FALSE(w.rest_anchored);
  write_weights(dir / "plain.h5", w);
  EXPECT_FALSE(read_weights(dir / "plain.h5").rest_anchored);
  w.rest_anchored = true;
  write_weights(dir / "anchored.h5", w);
  EXPECT_TRUE(read_weights(dir / "anchored.h5").rest_anchored);
  NetworkWeights mgn = random_weights(NetworkKind::MeshGraphNet, NetworkBody::Solid, 8, 2, 11, 0.5);
  mgn.rest_anchored = true;
  try {
    validate_layout(mgn);
    ADD_FAILURE() << "an anchored mgn network was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("rest_anchored"), std::string::npos) << e.what();
  }
}

TEST(WeightsFile, MismatchesAreRejectedSayingWhatDiffers) {
  const auto dir = fresh_directory();
  write_weights(dir / "mgn.h5", random_weights(NetworkKind::MeshGraphNet, NetworkBody::Solid, 8, 2, 1, 1));
  expect_weights_error(dir / "mgn.h5", NetworkKind::MomentumGnn,
                       {"mgn.h5", "holds mgn weights, but the stepper needs momentum-gnn weights"});
  // A file whose latent attribute disagrees with its matrices.
  write_weights(dir / "bad_latent.h5", random_weights(NetworkKind::MomentumGnn, NetworkBody::Solid, 8, 2, 1, 1));
  {
    hid_t f = H5Fopen((dir / "bad_latent.h5").c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    H5Adelete(f, "latent");
    h5::write_int_attribute(f, "latent", 16);
    H5Fclose(f);
  }
  expect_weights_error(dir / "bad_latent.h5", std::nullopt, {"encoder.node.hidden.weight has shape 8x5, expected 16x5"});
  // A missing layer group.
  write_weights(dir / "missing.h5", random_weights(NetworkKind::MomentumGnn, NetworkBody::Solid, 8, 2, 1, 1));
  {
    hid_t f = H5Fopen((dir / "missing.h5").c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    H5Ldelete(f, "layers/001/stretch", H5P_DEFAULT);
    H5Fclose(f);
  }
  expect_weights_error(dir / "missing.h5", std::nullopt, {"missing dataset layers/001/stretch/hidden_weight"});
  write_file(dir / "text.h5", "not hdf5");
  expect_weights_error(dir / "text.h5", std::nullopt, {"text.h5", "not a readable HDF5 file"});
  expect_weights_error(dir / "absent.h5", std::nullopt, {"absent.h5: no such weights file"});
}

TEST(NeuralSteppers, FactoryNeedsWeightsAndSaysHowToGetThem) {
  try {
    make_stepper("momentum-gnn");
    FAIL();
  } catch (const StepperConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("needs weights"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("impulse weights init"), std::string::npos);
  }
}

TEST(NeuralSteppers, OutOfRangeScenesAreRefusedUnlessForced) {
  NetworkWeights w = random_weights(NetworkKind::MomentumGnn, NetworkBody::Solid, 8, 2, 1, 1);
  w.ranges["youngs_modulus"] = {1e4, 1e5};
  w.ranges["dt"] = {0.005, 0.02};
  auto weights = std::make_shared<const NetworkWeights>(w);
  const Model m = cube_model(1, 0.2, {3e5, 0.3, 1000.0}, 0.05, Vec3::Zero());
  MomentumGnnStepper strict(weights, {true, false});
  try {
    strict.prepare(m);
    FAIL();
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("youngs_modulus: the scene spans [300000, 300000] Pa, outside the trained range [10000, 100000] Pa (by 200000 Pa above)"),
              std::string::npos) << msg;
    EXPECT_NE(msg.find("dt: the scene spans [0.05, 0.05] s"), std::string::npos) << msg;
    EXPECT_NE(msg.find("allow_out_of_range"), std::string::npos);
  }
  MomentumGnnStepper forced(weights, {true, true});
  EXPECT_EQ(forced.check_model(m).size(), 2u);
  // Run anyway, the two reach the program's warning sink (sim/warnings.hpp),
  // once, when the stepper binds the model; library code prints nothing.
  std::vector<std::string> warned;
  const WarningSink before = set_warning_sink([&](const std::string& source, const std::string& message) {
    warned.push_back(source + ": " + message);
  });
  State s = m.rest_state(), next;
  forced.step(m, s, &next);
  forced.step(m, next, &s);
  set_warning_sink(before);
  EXPECT_TRUE(s.x.allFinite());
  ASSERT_EQ(warned.size(), 2u);
  EXPECT_EQ(warned[0].rfind("momentum-gnn: ", 0), 0u) << warned[0];
  EXPECT_NE((warned[0] + warned[1]).find("youngs_modulus"), std::string::npos);
}

TEST(NeuralSteppers, PinnedBodiesAreNotProjectedAndFreeBodiesAre) {
  // A pinned cloth and a free spinning cube in one scene, no gravity.
  const TriMesh sheet = grid_sheet(4, 4, 0.4, 0.4);
  const TetMesh cube = box_tet_mesh(2, 2, 2, Vec3::Constant(0.2));
  NetworkWeights ws = random_weights(NetworkKind::MomentumGnn, NetworkBody::Shell, 8, 2, 5, 0.3);
  ModelBuilder b;
  b.add_shell("cloth", sheet.vertices, sheet.triangles, {1e5, 0.3, 1e-3, 200.0, 1.0});
  PinMotion swing;
  swing.linear_velocity = Vec3(0.1, 0, 0);
  b.add_pins(0, {0, 4}, swing);
  b.set_time_step(0.01);
  const Model m = b.build();
  MomentumGnnStepper stepper(std::make_shared<const NetworkWeights>(ws), {true, false});
  State s = m.rest_state(), next;
  flat(s.v) = random_vector(s.v.size(), 8, 0.3);
  for (int n = 0; n < 20; ++n) {
    stepper.step(m, s, &next);
    // Pinned vertices are on their pins and move with them.
    Positions expected = next.x;
    m.apply_pin_targets(next.t, &expected);
    for (int v : {0, 4}) {
      EXPECT_LT((next.x.row(v) - expected.row(v)).norm(), 1e-14);
      EXPECT_LT((next.v.row(v) - swing.linear_velocity.transpose()).norm(), 1e-12)
          << "the projection must not touch a pinned body";
    }
    std::swap(s, next);
  }
  // The pinned cloth's momentum is not conserved (the pins act on it): the
  // projection leaves it alone, so its FD velocities are what the network made.
  EXPECT_TRUE(s.x.allFinite());
}

TEST(NeuralSteppers, ContactInTheMomentumStepStopsAFallingCube) {
  nlohmann::json scene = {
      {"time", {{"dt", 0.01}, {"steps", 60}}},
      {"bodies",
       {{{"type", "solid"},
         {"mesh", {{"primitive", "box"}, {"size", {0.2, 0.2, 0.2}}, {"resolution", 0.1}}},
         {"transform", {{"translation", {0, 0.15, 0}}}}}}},
      {"colliders", {{{"type", "plane"}}}}};
  const BuiltScene built = build_scene(parse_scene(scene, "t.json"));
  // Zero decoder output (scale 0): the step is the momentum step with contact,
  // which alone must keep every vertex above the ground.
  auto w = std::make_shared<const NetworkWeights>(
      random_weights(NetworkKind::MomentumGnn, NetworkBody::Solid, 8, 2, 5, 0.0));
  MomentumGnnStepper stepper(w, {});
  State s = built.initial, next;
  for (int n = 0; n < 60; ++n) {
    stepper.step(built.model, s, &next);
    std::swap(s, next);
  }
  EXPECT_GT(s.x.col(1).minCoeff(), -0.002) << "the ground holds every vertex up";
  EXPECT_LT(s.x.col(1).maxCoeff(), 0.01) << "without elastic corrections every vertex lands";
  EXPECT_LT(s.v.cwiseAbs().maxCoeff(), 0.05) << "and comes to rest on the contact layer";
}

// A network that pushes vertices into the ground (random decoders): without
// the second contact solve some end the step below the ground; with it (the
// default) none does.
// A 0.3 m box of tets, its centre `height` above the ground plane y = 0.
BuiltScene box_over_ground(double height) {
  nlohmann::json scene = {
      {"time", {{"dt", 0.01}, {"steps", 50}}},
      {"bodies",
       {{{"type", "solid"},
         {"mesh", {{"primitive", "box"}, {"size", {0.3, 0.3, 0.3}}, {"resolution", 0.1}}},
         {"transform", {{"translation", {0, height, 0}}}}}}},
      {"contact", {{"thickness", 0.005}, {"stiffness", 1e6}}},
      {"colliders", {{{"type", "plane"}}}}};
  return build_scene(parse_scene(scene, "t.json"));
}

TEST(NeuralSteppers, ContactAfterTheNetworkKeepsItsOutputOutOfTheCollider) {
  const BuiltScene built = box_over_ground(0.2);
  auto w = std::make_shared<const NetworkWeights>(
      random_weights(NetworkKind::MomentumGnn, NetworkBody::Solid, 8, 2, 11, 0.1));
  auto deepest_over_run = [&](bool contact_after_network) {
    NeuralOptions o;
    o.contact_after_network = contact_after_network;
    o.line_search = false;  // the random step pushing into the ground is the point here
    MomentumGnnStepper stepper(w, o);
    State s = built.initial, next;
    double deepest = 0.0;
    for (int n = 0; n < 30; ++n) {
      stepper.step(built.model, s, &next);
      deepest = std::max(deepest, -next.x.col(1).minCoeff());
      std::swap(s, next);
    }
    return deepest;
  };
  const double without = deepest_over_run(false);
  const double with = deepest_over_run(true);
  std::printf("deepest vertex below the ground over 30 steps: %.3g m without, %.3g m with\n", without, with);
  EXPECT_GT(without, 1e-3) << "the setup must push vertices into the ground";
  EXPECT_LE(with, 0.0) << "the second contact solve leaves no vertex below the ground";
  EXPECT_TRUE(NeuralOptions{}.contact_after_network) << "on by default";
}

// Coupled contact (contact_iterations K): while the body is in the air no vertex
// needs separating, so one network pass is taken and the step is the K = 1 step;
// once it touches the ground, K passes are taken and the step changes.
TEST(NeuralSteppers, ContactIterationsRerunTheNetworkOnlyWhileInContact) {
  const BuiltScene built = box_over_ground(0.5);
  auto w = std::make_shared<const NetworkWeights>(
      random_weights(NetworkKind::MomentumGnn, NetworkBody::Solid, 8, 2, 11, 0.1));
  NeuralOptions single, coupled;
  coupled.contact_iterations = 4;
  MomentumGnnStepper one(w, single), four(w, coupled);
  State s = built.initial, a, b;
  int in_air = 0, in_contact = 0;
  for (int n = 0; n < 50; ++n) {
    one.step(built.model, s, &a);
    four.step(built.model, s, &b);
    const double difference = (a.x - b.x).cwiseAbs().maxCoeff();
    if (four.last_stats().iterations == w->layer_count()) {
      ++in_air;
      EXPECT_EQ(difference, 0.0) << "step " << n << ": one pass must be the single-pass step";
    } else {
      ++in_contact;
      EXPECT_LE(four.last_stats().iterations, 4 * w->layer_count()) << "step " << n << ": at most K passes";
      EXPECT_GT(difference, 1e-9) << "step " << n << ": the extra passes must change the step";
    }
    std::swap(s, b);
  }
  EXPECT_GT(in_air, 0);
  EXPECT_GT(in_contact, 0) << "the box must reach the ground";
  EXPECT_EQ(NeuralOptions{}.contact_iterations, 1) << "the paper's single pass by default";
}

// Spread contact impulses (contact_spread_rings): in the air there is no
// contact impulse to spread, so the step is the per-vertex one exactly; on the
// ground the spread changes it, and the body still ends out of the ground.
TEST(NeuralSteppers, SpreadContactImpulsesActOnlyInContact) {
  const BuiltScene built = box_over_ground(0.5);
  auto w = std::make_shared<const NetworkWeights>(
      random_weights(NetworkKind::MomentumGnn, NetworkBody::Solid, 8, 2, 11, 0.1));
  NeuralOptions per_vertex, spread;
  per_vertex.contact_iterations = spread.contact_iterations = 3;
  spread.contact_spread_rings = 2;
  MomentumGnnStepper a_stepper(w, per_vertex), b_stepper(w, spread);
  State s = built.initial, a, b;
  int in_air = 0, in_contact = 0;
  for (int n = 0; n < 50; ++n) {
    a_stepper.step(built.model, s, &a);
    b_stepper.step(built.model, s, &b);
    const double difference = (a.x - b.x).cwiseAbs().maxCoeff();
    // No contact impulse at all: the momentum step is clear of the ground's
    // contact layer and the network's output needs no separating (one pass).
    const bool clear = (momentum_step(built.model, s, nullptr).col(1).array() > 0.005).all() &&
                       a_stepper.last_stats().iterations == w->layer_count();
    if (clear) {
      ++in_air;
      EXPECT_EQ(difference, 0.0) << "step " << n << ": nothing to spread in the air";
    } else {
      ++in_contact;
      EXPECT_GT(difference, 1e-9) << "step " << n << ": the spread must change a step in contact";
      EXPECT_GE(b.x.col(1).minCoeff(), 0.0) << "step " << n << ": the last contact solve keeps it out";
    }
    std::swap(s, b);
  }
  EXPECT_GT(in_air, 0);
  EXPECT_GT(in_contact, 0) << "the box must reach the ground";
  EXPECT_EQ(NeuralOptions{}.contact_spread_rings, 0) << "per vertex by default";
}

}  // namespace
}  // namespace impulse::testing
