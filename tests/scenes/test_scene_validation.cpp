// Every validation error path of the scene format names the file and the JSON
// path (or the mesh file) of what is wrong.
#include <gtest/gtest.h>

#include "io/json_reader.hpp"
#include "scenes/scene_builder.hpp"
#include "tests/support/temp_files.hpp"

namespace impulse::testing {
namespace {

nlohmann::json valid_scene() {
  return nlohmann::json::parse(R"({
    "time": {"dt": 0.01, "steps": 3},
    "gravity": [0, -9.81, 0],
    "bodies": [
      {"name": "cube", "type": "solid",
       "mesh": {"primitive": "box", "size": [0.2, 0.2, 0.2], "resolution": 0.1},
       "material": {"youngs_modulus": 1e5, "poisson_ratio": 0.3, "density": 1000}},
      {"name": "cloth", "type": "shell",
       "mesh": {"primitive": "sheet", "size": [0.5, 0.5], "resolution": 0.1},
       "material": {"thickness": 0.001},
       "pins": [{"vertices": [0, 1]}]}
    ]
  })");
}

/// Expects parse + build of `scene` to fail with a message containing each fragment.
void expect_scene_error(const nlohmann::json& scene, const std::vector<std::string>& fragments,
                        const std::filesystem::path& file = "scene.json") {
  try {
    build_scene(parse_scene(scene, file));
    FAIL() << "expected an error containing '" << fragments[0] << "'";
  } catch (const SceneError& e) {
    for (const auto& f : fragments)
      EXPECT_NE(std::string(e.what()).find(f), std::string::npos)
          << "missing '" << f << "' in: " << e.what();
  }
}

TEST(SceneValidation, TheValidSceneBuilds) {
  const BuiltScene s = build_scene(parse_scene(valid_scene(), "scene.json"));
  EXPECT_EQ(s.model.bodies().size(), 2u);
  EXPECT_EQ(s.spec.steps, 3);
  EXPECT_EQ(s.model.pin_groups().size(), 1u);
  EXPECT_EQ(s.body_energies[1].size(), 2u);
}

// The fold deformation mirrors what lies beyond its plane through it: the
// folded points keep their distance to the plane and end up on the near side.
TEST(SceneValidation, FoldMirrorsThePartBeyondThePlane) {
  auto s = valid_scene();
  s["bodies"].erase(1);
  s["bodies"][0]["initial_deformation"] = {{"type", "fold"}, {"normal", {0, 2, 0}}, {"offset", 0.05}};
  const BuiltScene b = build_scene(parse_scene(s, "scene.json"));
  const Positions& rest = b.model.rest_positions();
  const Positions& x = b.initial.x;
  int folded = 0;
  for (int i = 0; i < x.rows(); ++i) {
    const double above = rest(i, 1) - 0.05;  // the box is centred at the origin
    EXPECT_NEAR(x(i, 1), above > 0 ? 0.05 - above : rest(i, 1), 1e-12) << "vertex " << i;
    EXPECT_DOUBLE_EQ(x(i, 0), rest(i, 0));
    folded += above > 0;
  }
  EXPECT_GT(folded, 0);
  s["bodies"][0]["initial_deformation"]["normal"] = {0, 0, 0};
  expect_scene_error(s, {"bodies[0].initial_deformation.normal", "nonzero"});
}

// Regression: a primitive given by vertex_count (no resolution) was rejected
// with "resolution: expected a number in (0, inf), got 0".
TEST(SceneValidation, APrimitiveByVertexCountBuilds) {
  auto s = valid_scene();
  s["bodies"][0]["mesh"].erase("resolution");
  s["bodies"][0]["mesh"]["vertex_count"] = 200;
  const BuiltScene b = build_scene(parse_scene(s, "scene.json"));
  const int n = b.model.bodies()[0].vertex_count;
  EXPECT_GT(n, 100);
  EXPECT_LT(n, 400);
}

TEST(SceneValidation, UnknownKeysAreErrorsNamingThePath) {
  auto s = valid_scene();
  s["gravty"] = {0, 0, 0};
  expect_scene_error(s, {"scene.json: gravty: unknown key", "valid here:"});
  s = valid_scene();
  s["bodies"][1]["material"]["poison_ratio"] = 0.3;
  expect_scene_error(s, {"bodies[1].material.poison_ratio: unknown key", "poisson_ratio"});
  s = valid_scene();
  s["bodies"][0]["mesh"]["colour"] = "red";
  expect_scene_error(s, {"bodies[0].mesh.colour: unknown key"});
  s = valid_scene();
  s["time"]["step"] = 3;
  expect_scene_error(s, {"time.step: unknown key"});
}

TEST(SceneValidation, WrongTypesAreErrors) {
  auto s = valid_scene();
  s["time"]["dt"] = "0.01";
  expect_scene_error(s, {"time.dt: expected a number, got a string"});
  s = valid_scene();
  s["gravity"] = {0, -9.81};
  expect_scene_error(s, {"gravity: expected an array of 3 numbers"});
  s = valid_scene();
  s["bodies"] = {{"name", "x"}};
  expect_scene_error(s, {"bodies: expected an array of objects"});
  s = valid_scene();
  s["bodies"][0]["type"] = "liquid";
  expect_scene_error(s, {"bodies[0].type: expected one of \"solid\", \"shell\""});
  s = valid_scene();
  s["bodies"][1]["pins"][0]["vertices"] = {0, -1};
  expect_scene_error(s, {"bodies[1].pins[0].vertices: element 1: expected a non-negative integer"});
  s = valid_scene();
  s["gravity"] = {0, "NaN", 0};
  expect_scene_error(s, {"gravity: element 1: expected a finite number"});
}

TEST(SceneValidation, OutOfRangeValuesAreErrors) {
  struct Case {
    std::vector<std::string> path;
    nlohmann::json value;
    std::string fragment;
  } cases[] = {
      {{"bodies", "1", "material", "poisson_ratio"}, 0.7,
       "bodies[1].material.poisson_ratio: expected a number in (-1, 0.5), got 0.7"},
      {{"bodies", "0", "material", "youngs_modulus"}, -5, "bodies[0].material.youngs_modulus"},
      {{"bodies", "0", "material", "density"}, 0, "bodies[0].material.density"},
      {{"bodies", "1", "material", "thickness"}, 0, "bodies[1].material.thickness"},
      {{"time", "dt"}, 0, "time.dt: expected a number in (0, 10]"},
      {{"time", "dt"}, 11, "time.dt: expected a number in (0, 10], got 11"},
      {{"time", "steps"}, 0, "time.steps: expected an integer in [1"},
      {{"bodies", "0", "mesh", "resolution"}, -0.1, "bodies[0].mesh.resolution"},
      {{"bodies", "0", "transform"}, nlohmann::json{{"scale", -1}}, "bodies[0].transform.scale"},
      {{"bodies", "1", "pins", "0", "release_time"}, -1, "bodies[1].pins[0].release_time"},
      {{"bodies", "1", "pins", "0", "vertices"}, {0, 100000}, "bodies[1].pins.vertices"},
  };
  for (const Case& c : cases) {
    auto s = valid_scene();
    nlohmann::json* at = &s;
    for (const auto& k : c.path)
      at = std::isdigit(k[0]) ? &(*at)[std::stoul(k)] : &(*at)[k];
    *at = c.value;
    SCOPED_TRACE(c.fragment);
    if (c.fragment.find("pins.vertices") != std::string::npos)
      expect_scene_error(s, {"bodies[1].pins[0].vertices: vertex 100000 is outside"});
    else
      expect_scene_error(s, {c.fragment});
  }
}

TEST(SceneValidation, StructuralErrors) {
  auto s = valid_scene();
  s["time"]["duration"] = 1.0;
  expect_scene_error(s, {"time: give steps or duration, not both"});
  s = valid_scene();
  s["bodies"] = nlohmann::json::array();
  expect_scene_error(s, {"bodies: the scene has no bodies"});
  s = valid_scene();
  s.erase("bodies");
  expect_scene_error(s, {"bodies: missing (required)"});
  s = valid_scene();
  s["bodies"][0]["mesh"]["file"] = "cube.msh";
  expect_scene_error(s, {"bodies[0].mesh: give exactly one of file and primitive"});
  s = valid_scene();
  s["bodies"][0]["mesh"]["vertex_count"] = 100;
  expect_scene_error(s, {"bodies[0].mesh: give exactly one of resolution (m) and vertex_count"});
  s = valid_scene();
  s["bodies"][0]["mesh"]["primitive"] = "sheet";
  expect_scene_error(s, {"bodies[0].mesh.primitive: a sheet has no volume"});
  s = valid_scene();
  s["bodies"][1]["pins"][0]["box"] = {{"min", {5, 5, 5}}, {"max", {6, 6, 6}}};
  expect_scene_error(s, {"bodies[1].pins[0]: give exactly one of vertices, box and nearest"});
  s = valid_scene();
  s["bodies"][1]["pins"][0] = {{"box", {{"min", {5, 5, 5}}, {"max", {6, 6, 6}}}}};
  expect_scene_error(s, {"bodies[1].pins[0].box: the box contains no vertex"});
  s = valid_scene();
  s["bodies"][0]["initial_deformation"] = {{"type", "affine"},
                                           {"matrix", {{-1, 0, 0}, {0, 1, 0}, {0, 0, 1}}}};
  expect_scene_error(s, {"bodies[0].initial_deformation.matrix: must have a positive determinant"});
  s = valid_scene();
  s["colliders"] = {{{"type", "plane"}, {"frction", 0.3}}};
  expect_scene_error(s, {"colliders[0].frction: unknown key"});
  s = valid_scene();
  s["colliders"] = {{{"type", "cone"}}};
  expect_scene_error(s, {"colliders[0].type: expected one of"});
  s = valid_scene();
  s["contact"] = {{"stiffness", -1}};
  expect_scene_error(s, {"contact.stiffness: expected a number in (0, inf)"});
  s = valid_scene();
  s["steppers"] = {{"default", "rk4"}};
  expect_scene_error(s, {"steppers.default: unknown stepper 'rk4' (valid: ie"});
  s = valid_scene();
  s["steppers"] = {{"ie", {{"tolerance", "tight"}}}};
  expect_scene_error(s, {"steppers.ie.tolerance: expected a number, got a string \"tight\""});
  s = valid_scene();
  s["steppers"] = {{"mgn", {{"allow_out_of_rang", true}}}};
  expect_scene_error(s, {"steppers.mgn.allow_out_of_rang: unknown option for the mgn stepper"});
  s = valid_scene();
  s["steppers"] = {{"momentum-gnn", {{"weights", "missing.h5"}}}};
  expect_scene_error(s, {"steppers.momentum-gnn.weights", "missing.h5"});
}

// Network options without weights are valid in a scene: the weights come from
// --weights or the shipped defaults (regression: the parser demanded them).
TEST(SceneValidation, NetworkOptionsWithoutWeightsAreValid) {
  auto s = valid_scene();
  s["steppers"] = {{"momentum-gnn", {{"allow_out_of_range", true}}}, {"mgn-vp", {{"velocity_projection", true}}}};
  const SceneSpec spec = parse_scene(s, "scene.json");
  EXPECT_EQ(spec.stepper_options["momentum-gnn"]["allow_out_of_range"], true);
  EXPECT_FALSE(spec.stepper_options["momentum-gnn"].contains("weights"));
}

TEST(SceneValidation, MissingUnreadableAndBadMeshFiles) {
  const auto dir = fresh_directory();
  auto s = valid_scene();
  s["bodies"][0]["mesh"] = {{"file", "missing.msh"}};
  expect_scene_error(s, {"bodies[0].mesh.file: mesh file", "missing.msh' does not exist"},
                     dir / "scene.json");
  std::filesystem::create_directories(dir / "meshdir.msh");
  s["bodies"][0]["mesh"] = {{"file", "meshdir.msh"}};
  expect_scene_error(s, {"bodies[0].mesh.file", "is a directory"}, dir / "scene.json");
  write_file(dir / "garbage.msh", "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Nodes\n1 2 1 2\ntruncated");
  s["bodies"][0]["mesh"] = {{"file", "garbage.msh"}};
  expect_scene_error(s, {"bodies[0].mesh", "garbage.msh"}, dir / "scene.json");
  // A mesh with only triangles has no elements a solid can use.
  write_file(dir / "tris.msh",
             "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n3\n1 0 0 0\n2 1 0 0\n3 0 1 0\n"
             "$EndNodes\n$Elements\n1\n1 2 2 0 1 1 2 3\n$EndElements\n");
  s["bodies"][0]["mesh"] = {{"file", "tris.msh"}};
  expect_scene_error(s, {"bodies[0].mesh", "tris.msh: the mesh has no tetrahedra"},
                     dir / "scene.json");
  // A tet of zero volume (four coplanar nodes) is an inverted rest element.
  write_file(dir / "flat.msh",
             "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n4\n1 0 0 0\n2 1 0 0\n3 0 1 0\n"
             "4 1 1 0\n$EndNodes\n$Elements\n1\n1 4 2 0 1 1 2 3 4\n$EndElements\n");
  s["bodies"][0]["mesh"] = {{"file", "flat.msh"}};
  expect_scene_error(s, {"bodies[0]", "tet 0 has non-positive rest volume"}, dir / "scene.json");
  // An open surface cannot be tetrahedralized for a solid.
  write_file(dir / "open.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 2 4\n");
  s["bodies"][0]["mesh"] = {{"file", "open.obj"}};
  expect_scene_error(s, {"bodies[0].mesh", "open or non-manifold"}, dir / "scene.json");
}

TEST(SceneValidation, JsonSyntaxErrorsNameLineAndColumn) {
  const auto dir = fresh_directory();
  const auto file = write_file(dir / "broken.json", "{\n  \"time\": {\"dt\": 0.01,,}\n}\n");
  try {
    parse_scene_file(file);
    FAIL();
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("broken.json:2:"), std::string::npos) << e.what();
  }
  std::string deep(200, '[');
  deep += std::string(200, ']');
  const auto nested = write_file(dir / "deep.json", "{\"bodies\": " + deep + "}");
  try {
    parse_scene_file(nested);
    FAIL();
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("nested deeper than"), std::string::npos) << e.what();
  }
  try {
    parse_scene_file(dir / "nope.json");
    FAIL();
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("nope.json: cannot open"), std::string::npos);
  }
  try {
    parse_scene_file(dir);
    FAIL();
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("is a directory"), std::string::npos);
  }
}

}  // namespace
}  // namespace impulse::testing
