// Scene-file parsing and validation (docs/scene-format.md). Every key of every
// object is read here, so unknown keys are caught by JsonObject::finish().
#include <cmath>

#include <Eigen/Geometry>

#include "io/input_file.hpp"
#include "io/json_reader.hpp"
#include "scene_format/scene_spec.hpp"
#include "scene_format/stepper_options.hpp"

namespace impulse {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// The `contact` object's parameters (absent: the defaults).
ContactParameters parse_contact_parameters(std::optional<JsonObject> c) {
  ContactParameters p;
  if (!c) return p;
  p.stiffness = c->positive("stiffness", p.stiffness);
  p.thickness = c->positive("thickness", p.thickness);
  p.friction_velocity = c->positive("friction_velocity", p.friction_velocity);
  c->finish();
  return p;
}

Mat3 parse_rotation(JsonObject r) {
  Mat3 R = Mat3::Identity();
  const bool axis_angle = r.has("axis") || r.has("angle_deg");
  const bool euler = r.has("euler_deg");
  if (axis_angle && euler) r.fail("", "give either axis + angle_deg or euler_deg, not both");
  if (euler) {
    const Vec3 e = r.vec3("euler_deg") * M_PI / 180.0;  // extrinsic X, then Y, then Z
    R = (Eigen::AngleAxisd(e.z(), Vec3::UnitZ()) * Eigen::AngleAxisd(e.y(), Vec3::UnitY()) *
         Eigen::AngleAxisd(e.x(), Vec3::UnitX()))
            .toRotationMatrix();
  } else if (axis_angle) {
    const Vec3 axis = r.vec3("axis");
    if (!(axis.norm() > 0)) r.fail("axis", "must be a nonzero vector");
    R = Eigen::AngleAxisd(r.number("angle_deg") * M_PI / 180.0, axis.normalized()).toRotationMatrix();
  } else {
    r.fail("", "expected axis + angle_deg or euler_deg");
  }
  r.finish();
  return R;
}

TransformSpec parse_transform(JsonObject t) {
  TransformSpec s;
  s.translation = t.vec3("translation", Vec3::Zero());
  if (auto r = t.optional_object("rotation")) s.rotation = parse_rotation(*r);
  if (t.has("scale")) {
    const nlohmann::json& v = t.raw("scale");
    if (v.is_number()) {
      s.scale = Vec3::Constant(t.positive("scale", 1.0));
    } else {
      s.scale = t.vec3("scale");
      if (!(s.scale.minCoeff() > 0)) t.fail("scale", "every component must be positive");
    }
  }
  t.finish();
  return s;
}

HoleSpec parse_holes(JsonObject h) {
  HoleSpec s;
  s.shape = h.choice("shape", "star", {"star", "circle", "square"});
  s.count = h.integer("count", 1, 1, 100);
  s.radius = h.positive("radius", 0.1);
  s.inner_ratio = h.number_in("inner_ratio", 0.45, 0.0, 1.0, true, true);
  h.finish();
  return s;
}

PrimitiveSpec parse_primitive(JsonObject& m, BodyKind kind) {
  PrimitiveSpec p;
  p.kind = m.choice("primitive", "", {"box", "sphere", "torus", "sheet"});
  if (p.kind == "sheet" && kind == BodyKind::Solid)
    m.fail("primitive", "a sheet has no volume; use \"type\": \"shell\" for a sheet");
  if (p.kind == "box") {
    p.size = m.vec3("size", Vec3::Ones());
    if (!(p.size.minCoeff() > 0)) m.fail("size", "every edge must be positive");
  } else if (p.kind == "sheet") {
    const auto size = m.numbers("size", 2);
    p.size = Vec3(size[0], 0.0, size[1]);
    if (!(size[0] > 0 && size[1] > 0)) m.fail("size", "both edges must be positive");
    if (auto h = m.optional_object("holes")) {
      p.holes = parse_holes(*h);
      const double cell = std::min(size[0], size[1]) /
                          (p.holes.count == 5 ? 2.0 : std::ceil(std::sqrt(double(p.holes.count))));
      if (!(p.holes.radius < 0.45 * cell))
        m.fail("holes.radius", "holes this large overlap or leave the sheet (radius must be < " +
                                   std::to_string(0.45 * cell) + " m)");
    }
  } else if (p.kind == "sphere") {
    p.radius = m.positive("radius", 0.5);
  } else {
    p.major_radius = m.positive("major_radius", 0.5);
    p.minor_radius = m.positive("minor_radius", 0.15);
    if (!(p.minor_radius < p.major_radius))
      m.fail("minor_radius", "must be smaller than major_radius");
  }
  const bool has_res = m.has("resolution"), has_count = m.has("vertex_count");
  if (has_res == has_count) m.fail("", "give exactly one of resolution (m) and vertex_count");
  p.resolution = m.number_in("resolution", 0.0, 0.0, kInf, /*open_lo=*/has_res, true);
  p.vertex_count = m.integer("vertex_count", 0, has_count ? 8 : 0, 2000000);
  return p;
}

MeshSpec parse_mesh(JsonObject m, BodyKind kind, const std::filesystem::path& scene_dir) {
  MeshSpec s;
  const bool file = m.has("file"), primitive = m.has("primitive");
  if (file == primitive) m.fail("", "give exactly one of file and primitive");
  if (file) {
    const std::filesystem::path p = m.string("file");
    s.file = p.is_absolute() ? p : scene_dir / p;
    if (const std::string why = input_file_problem(s.file, "does not exist"); !why.empty())
      m.fail("file", "mesh file '" + s.file.string() + "' " + why);
    s.tet_size = m.number_in("tet_size", 0.0, 0.0, kInf, false, true);
  } else {
    s.primitive = parse_primitive(m, kind);
  }
  m.finish();
  return s;
}

void parse_material(JsonObject m, BodySpec* b) {
  const auto E = [&](double d) { return m.positive("youngs_modulus", d); };
  const auto nu = [&](double d) { return m.number_in("poisson_ratio", d, -1.0, 0.5, true, true); };
  if (b->kind == BodyKind::Solid) {
    b->solid.youngs_modulus = E(b->solid.youngs_modulus);
    b->solid.poisson_ratio = nu(b->solid.poisson_ratio);
    b->solid.density = m.positive("density", b->solid.density);
  } else {
    b->shell.youngs_modulus = E(b->shell.youngs_modulus);
    b->shell.poisson_ratio = nu(b->shell.poisson_ratio);
    b->shell.density = m.positive("density", b->shell.density);
    b->shell.thickness = m.positive("thickness", b->shell.thickness);
    b->shell.bending_scale = m.number_in("bending_scale", 1.0, 0.0, kInf, false, true);
  }
  m.finish();
}

DeformationSpec parse_deformation(JsonObject d) {
  DeformationSpec s;
  s.kind = d.choice("type", "", {"affine", "twist", "bend", "fold"});
  if (s.kind == "affine") {
    const nlohmann::json& rows = d.raw("matrix");
    bool ok = rows.is_array() && rows.size() == 3;
    for (size_t r = 0; ok && r < 3; ++r) {
      ok = rows[r].is_array() && rows[r].size() == 3;
      for (size_t c = 0; ok && c < 3; ++c) {
        ok = rows[r][c].is_number() && std::isfinite(rows[r][c].get<double>());
        if (ok) s.affine(r, c) = rows[r][c].get<double>();
      }
    }
    if (!ok) d.fail("matrix", "expected a 3x3 array of finite numbers (rows)");
    if (!(s.affine.determinant() > 0))
      d.fail("matrix", "must have a positive determinant (it would invert the body)");
  } else if (s.kind == "twist") {
    s.axis = d.vec3("axis", Vec3::UnitY());
    if (!(s.axis.norm() > 0)) d.fail("axis", "must be a nonzero vector");
    s.axis.normalize();
    s.rate = d.number("rate");
  } else if (s.kind == "fold") {
    s.normal = d.vec3("normal", Vec3::UnitX());
    if (!(s.normal.norm() > 0)) d.fail("normal", "must be a nonzero vector");
    s.normal.normalize();
    s.offset = d.number("offset", 0.0);
  } else {
    s.direction = d.vec3("direction", Vec3::UnitX());
    s.normal = d.vec3("normal", Vec3::UnitY());
    if (!(s.direction.norm() > 0)) d.fail("direction", "must be a nonzero vector");
    s.direction.normalize();
    s.normal -= s.normal.dot(s.direction) * s.direction;
    if (!(s.normal.norm() > 1e-9)) d.fail("normal", "must not be parallel to direction");
    s.normal.normalize();
    s.curvature = d.number("curvature");
  }
  d.finish();
  return s;
}

PinMotion parse_pin_motion(JsonObject m, PinMotion motion) {
  motion.linear_velocity = m.vec3("linear_velocity", Vec3::Zero());
  motion.angular_velocity = m.vec3("angular_velocity", Vec3::Zero());
  motion.pivot = m.vec3("pivot", Vec3::Zero());
  m.finish();
  return motion;
}

PinSpec parse_pin(JsonObject p) {
  PinSpec s;
  s.path = p.path();
  const int selectors = p.has("vertices") + p.has("box") + p.has("nearest");
  if (selectors != 1) p.fail("", "give exactly one of vertices, box and nearest");
  if (p.has("vertices")) {
    s.vertices = p.integers("vertices");
    if (s.vertices.empty()) p.fail("vertices", "is empty");
  }
  if (auto box = p.optional_object("box")) {
    const Vec3 lo = box->vec3("min"), hi = box->vec3("max");
    if (!(lo.array() <= hi.array()).all()) box->fail("", "min must not exceed max");
    box->finish();
    s.box = std::make_pair(lo, hi);
  }
  if (p.has("nearest")) {
    s.nearest = p.vec3_list("nearest");
    if (s.nearest.empty()) p.fail("nearest", "is empty");
  }
  s.motion.release_time = p.number_in("release_time", kInf, 0.0, kInf, false, false);
  if (auto m = p.optional_object("motion")) s.motion = parse_pin_motion(*m, s.motion);
  p.finish();
  return s;
}

BodySpec parse_body(JsonObject b, size_t index, const std::filesystem::path& dir) {
  BodySpec s;
  s.path = b.path();
  s.name = b.string("name", "body" + std::to_string(index));
  s.kind = b.choice("type", "", {"solid", "shell"}) == "solid" ? BodyKind::Solid : BodyKind::Shell;
  s.mesh = parse_mesh(b.object("mesh"), s.kind, dir);
  if (auto t = b.optional_object("transform")) s.transform = parse_transform(*t);
  if (auto m = b.optional_object("material")) parse_material(*m, &s);
  if (auto v = b.optional_object("initial_velocity")) {
    s.linear_velocity = v->vec3("linear", Vec3::Zero());
    s.angular_velocity = v->vec3("angular", Vec3::Zero());
    v->finish();
  }
  if (auto d = b.optional_object("initial_deformation")) s.deformation = parse_deformation(*d);
  if (b.has("pins"))
    for (JsonObject& p : b.objects("pins")) s.pins.push_back(parse_pin(p));
  b.finish();
  return s;
}

void parse_time(JsonObject t, SceneSpec* s) {
  // A step over 10 s is not a time step of a deformable body; the bound keeps
  // dt * velocity and step counts far from overflow.
  s->dt = t.number_in("dt", s->dt, 0.0, 10.0, true, false);
  if (t.has("steps") && t.has("duration")) t.fail("", "give steps or duration, not both");
  if (t.has("steps")) {
    s->steps = t.integer("steps", 1, 1, 100000000);
  } else {
    const double duration = t.positive("duration", 1.0);
    if (!(duration / s->dt <= 1e8))
      t.fail("duration", "duration / dt = " + std::to_string(duration / s->dt) + " steps, more than 1e8");
    s->steps = std::max(1, static_cast<int>(std::lround(duration / s->dt)));
  }
  t.finish();
}

void parse_steppers(JsonObject st, SceneSpec* s) {
  const auto names = stepper_names();
  s->default_stepper = st.string("default", "ie");
  if (std::find(names.begin(), names.end(), s->default_stepper) == names.end()) {
    std::string valid;
    for (const auto& n : names) valid += (valid.empty() ? "" : ", ") + n;
    st.fail("default", "unknown stepper '" + s->default_stepper + "' (valid: " + valid + ")");
  }
  for (const auto& name : names) {
    if (!st.has(name)) continue;
    nlohmann::json options = st.raw(name);
    // Weights files named in a scene resolve relative to the scene file.
    if (options.is_object() && options.contains("weights") && options["weights"].is_string()) {
      const std::filesystem::path w = options["weights"].get<std::string>();
      if (w.is_relative()) options["weights"] = (s->file.parent_path() / w).lexically_normal().string();
    }
    try {
      validate_stepper_options(name, options, st.path_of(name));
    } catch (const std::invalid_argument& e) {
      throw SceneError(st.file() + ": " + e.what());
    }
    s->stepper_options[name] = options;
  }
  st.finish();
}

/// A scene may only write below the working directory: its output directory is
/// relative and never climbs out with "..", so that running a scene from
/// someone else cannot write anywhere else (`impulse run --out` can).
bool stays_inside(const std::filesystem::path& p) {
  if (p.is_absolute() || p.has_root_name() || p.has_root_directory()) return false;
  for (const auto& part : p)
    if (part == "..") return false;
  return true;
}

void parse_output(JsonObject o, SceneSpec* s) {
  s->output.directory = o.string("directory", "");
  if (!stays_inside(s->output.directory))
    o.fail("directory", "must be a relative path without '..' (a scene writes only below the working "
                        "directory; pass --out to write elsewhere), got '" + s->output.directory + "'");
  s->output.every = o.integer("every", 1, 1, 1000000);
  s->output.obj = o.boolean("obj", false);
  s->output.ply = o.boolean("ply", false);
  o.finish();
}

}  // namespace

SceneSpec parse_scene(const nlohmann::json& json, const std::filesystem::path& file) {
  JsonObject root(json, "", file.string());
  SceneSpec s;
  s.file = file;
  s.source = json;
  s.name = root.string("name", file.stem().string());
  if (s.name.empty() || s.name == "." || s.name == ".." || s.name.find_first_of("/\\") != std::string::npos)
    root.fail("name", "must be a plain name without '/' (it names the output directory out/<name>), got '" +
                          s.name + "'");
  s.description = root.string("description", "");
  if (auto t = root.optional_object("time")) parse_time(*t, &s);
  else s.steps = static_cast<int>(std::lround(1.0 / s.dt));
  s.gravity = root.vec3("gravity", s.gravity);
  const auto bodies = root.objects("bodies");
  if (bodies.empty()) root.fail("bodies", "the scene has no bodies");
  for (size_t i = 0; i < bodies.size(); ++i)
    s.bodies.push_back(parse_body(bodies[i], i, file.parent_path()));
  if (root.has("colliders")) {
    const nlohmann::json& c = root.raw("colliders");
    if (!c.is_array()) root.fail("colliders", "expected an array of objects, got " + c.dump());
    s.colliders = c;
  }
  s.contact = parse_contact_parameters(root.optional_object("contact"));
  if (auto st = root.optional_object("steppers")) parse_steppers(*st, &s);
  if (auto o = root.optional_object("output")) parse_output(*o, &s);
  root.finish();
  return s;
}

SceneSpec parse_scene_file(const std::filesystem::path& file) {
  return parse_scene(read_json_file(file.string()), file);
}

}  // namespace impulse
