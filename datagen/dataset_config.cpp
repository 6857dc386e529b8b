#include "datagen/dataset_config.hpp"

#include "io/json_reader.hpp"

namespace impulse {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// [lo, hi] with lo <= hi, both inside [min, max]; a single number means [x, x].
Interval interval(JsonObject& o, const std::string& key, Interval fallback, double min, double max) {
  if (!o.has(key)) {
    o.number(key, 0.0);  // marks the key as known
    return fallback;
  }
  const nlohmann::json& v = o.raw(key);
  Interval r;
  if (v.is_number()) {
    r.lo = r.hi = o.number(key);
  } else {
    const auto n = o.numbers(key, 2);
    r = {n[0], n[1]};
  }
  if (r.lo > r.hi)
    o.fail(key, "the range is inverted: [" + std::to_string(r.lo) + ", " + std::to_string(r.hi) + "]");
  if (r.lo < min || r.hi > max)
    o.fail(key, "must lie in [" + std::to_string(min) + ", " + std::to_string(max) + "]");
  return r;
}

}  // namespace

DatasetConfig parse_dataset_config(const nlohmann::json& json, const std::filesystem::path& file) {
  JsonObject o(json, "", file.string());
  DatasetConfig c;
  c.source = json;
  c.kind = o.choice("kind", "", {"solid", "cloth", "pinned_cloth"});
  const bool solid = c.kind == "solid";
  c.trajectories = o.integer("trajectories", 16, 1, 1000000);
  c.seed = static_cast<unsigned long>(o.integer("seed", 0, 0, std::numeric_limits<int>::max()));
  c.dt = o.positive("dt", c.dt);
  c.steps = o.integer("steps", 60, 1, 1000000);
  c.record_every = o.integer("record_every", 1, 1, 1000000);
  c.size_x = interval(o, "size_x", {0.2, 0.5}, 1e-4, 1e3);
  c.size_y = interval(o, "size_y", solid ? Interval{0.2, 0.5} : Interval{0, 0}, 0, 1e3);
  c.size_z = interval(o, "size_z", {0.2, 0.5}, 1e-4, 1e3);
  c.resolution = interval(o, "resolution", {0.05, 0.1}, 1e-4, 1e3);
  c.hole_probability = o.number_in("hole_probability", 0.0, 0.0, 1.0, false, false);
  c.rest_jitter = o.number_in("rest_jitter", 0.0, 0.0, 1.0, false, false);
  c.rest_jitter_min_quality = o.number_in("rest_jitter_min_quality", 0.03, 0.0, 1.0, true, true);
  c.youngs_modulus = interval(o, "youngs_modulus", solid ? Interval{1e4, 1e6} : Interval{1e5, 1e6}, 1e-9, 1e13);
  c.poisson_ratio = interval(o, "poisson_ratio", {0.2, 0.45}, -0.99, 0.499);
  c.density = interval(o, "density", solid ? Interval{500, 1500} : Interval{100, 400}, 1e-6, 1e6);
  c.thickness = interval(o, "thickness", {1e-3, 1e-3}, 1e-7, 1.0);
  c.affine_amplitude = o.number_in("affine_amplitude", 0.2, 0.0, 0.9, false, false);
  c.bend_amplitude = o.number_in("bend_amplitude", 0.2, 0.0, 2.0, false, false);
  c.twist_angle = o.number_in("twist_angle", 0.0, 0.0, 3.0, false, false);
  c.bend_angle = o.number_in("bend_angle", 0.0, 0.0, 3.0, false, false);
  c.max_speed = o.number_in("max_speed", 1.0, 0.0, 1e3, false, false);
  c.max_spin = o.number_in("max_spin", 2.0, 0.0, 1e3, false, false);
  c.pin_placement = o.choice("pin_placement", "vertices", {"vertices", "edge"});
  if (c.pin_placement == "edge" && o.has("pin_count"))
    o.fail("pin_count", "applies to \"pin_placement\": \"vertices\"; an edge pins every vertex on its part of the side");
  if (c.pin_placement == "vertices" && o.has("pin_edge_fraction"))
    o.fail("pin_edge_fraction", "applies to \"pin_placement\": \"edge\"");
  c.pin_count = interval(o, "pin_count", {1, 4}, 1, 1e6);
  c.pin_edge_fraction = interval(o, "pin_edge_fraction", {1, 1}, 1e-3, 1);
  c.force_magnitude = interval(o, "force_magnitude", {0, 20}, 0, 1e4);
  c.gravity = o.vec3("gravity", Vec3::Zero());
  c.ie_tolerance = o.positive("ie_tolerance", c.ie_tolerance);
  if (auto g = o.optional_object("ground")) {
    if (!solid) o.fail("ground", "only solid datasets can have a ground");
    c.ground.enabled = true;
    c.ground.drop_height = interval(*g, "drop_height", {0.05, 0.5}, 0, 1e3);
    c.ground.friction = interval(*g, "friction", {0, 0.5}, 0, 10);
    c.ground.stiffness = g->positive("stiffness", c.ground.stiffness);
    c.ground.thickness = g->positive("thickness", c.ground.thickness);
    g->finish();
  }
  if (!solid && c.twist_angle > 0) o.fail("twist_angle", "applies to solid datasets");
  if (!solid && c.rest_jitter > 0) o.fail("rest_jitter", "applies to solid datasets (tet meshes)");
  if (!solid && c.bend_angle > 0) o.fail("bend_angle", "applies to solid datasets (sheets use bend_amplitude)");
  if (c.kind != "pinned_cloth" && c.pin_placement != "vertices")
    o.fail("pin_placement", "applies to pinned_cloth datasets");
  o.finish();
  if (c.resolution.lo <= 0) o.fail("resolution", "must be positive");
  if (solid && c.size_y.lo <= 0) o.fail("size_y", "cuboid edges must be positive");
  return c;
}

DatasetConfig read_dataset_config(const std::filesystem::path& file) {
  return parse_dataset_config(read_json_file(file.string()), file);
}

}  // namespace impulse
