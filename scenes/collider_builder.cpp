#include "scenes/collider_builder.hpp"

#include <Eigen/Geometry>

#include "contact/mesh_level_set.hpp"
#include "mesh/surface_mesh_io.hpp"

namespace impulse {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

Mat3 rotation_of(JsonObject r) {
  Mat3 R = Mat3::Identity();
  if (r.has("euler_deg")) {
    const Vec3 e = r.vec3("euler_deg") * M_PI / 180.0;
    R = (Eigen::AngleAxisd(e.z(), Vec3::UnitZ()) * Eigen::AngleAxisd(e.y(), Vec3::UnitY()) *
         Eigen::AngleAxisd(e.x(), Vec3::UnitX())).toRotationMatrix();
  } else {
    const Vec3 axis = r.vec3("axis", Vec3::UnitY());
    if (!(axis.norm() > 0)) r.fail("axis", "must be a nonzero vector");
    R = Eigen::AngleAxisd(r.number("angle_deg", 0.0) * M_PI / 180.0, axis.normalized()).toRotationMatrix();
  }
  r.finish();
  return R;
}

ColliderMotion parse_motion(std::optional<JsonObject> m, const RigidPose& pose) {
  if (!m) return ColliderMotion::fixed(pose);
  const std::string type = m->choice("type", "static", {"static", "velocity", "keyframes"});
  if (type == "static") {
    m->finish();
    return ColliderMotion::fixed(pose);
  }
  if (type == "velocity") {
    const Vec3 v = m->vec3("linear", Vec3::Zero()), w = m->vec3("angular", Vec3::Zero());
    m->finish();
    return ColliderMotion::constant_velocity(pose, v, w);
  }
  const bool smooth = m->choice("interpolation", "linear", {"linear", "smooth"}) == "smooth";
  std::vector<Keyframe> keys;
  for (JsonObject& k : m->objects("keys")) {
    Keyframe f;
    f.time = k.number("time");
    f.position = k.vec3("position", pose.t);
    f.rotation = Eigen::Quaterniond(pose.R);
    if (auto r = k.optional_object("rotation")) f.rotation = Eigen::Quaterniond(rotation_of(*r));
    k.finish();
    keys.push_back(f);
  }
  m->finish();
  try {
    return ColliderMotion::keyframed(std::move(keys), smooth);
  } catch (const std::invalid_argument& e) {
    m->fail("keys", e.what());
  }
}

std::shared_ptr<const Collider> parse_collider(JsonObject c, size_t index,
                                               const std::filesystem::path& scene_file) {
  const std::string name = c.string("name", "collider" + std::to_string(index));
  const std::string type = c.choice("type", "", {"plane", "box", "sphere", "capsule", "torus", "mesh"});
  const double friction = c.number_in("friction", 0.0, 0.0, kInf, false, true);
  RigidPose pose;
  std::shared_ptr<const Shape> shape;
  if (type == "plane") {
    // Local frame: the plane y = 0 with outside +y; rotate +y onto `normal`.
    const Vec3 n = c.vec3("normal", Vec3::UnitY());
    if (!(n.norm() > 0)) c.fail("normal", "must be a nonzero vector");
    pose.R = Eigen::Quaterniond::FromTwoVectors(Vec3::UnitY(), n.normalized()).toRotationMatrix();
    pose.t = c.vec3("point", Vec3::Zero());
    shape = make_plane();
  } else {
    Vec3 scale = Vec3::Ones();
    if (auto t = c.optional_object("transform")) {
      pose.t = t->vec3("translation", Vec3::Zero());
      if (auto r = t->optional_object("rotation")) pose.R = rotation_of(*r);
      if (type == "mesh" && t->has("scale")) {
        const nlohmann::json& s = t->raw("scale");
        scale = s.is_number() ? Vec3::Constant(t->positive("scale", 1.0)) : t->vec3("scale");
        if (!(scale.minCoeff() > 0)) t->fail("scale", "every component must be positive");
      }
      t->finish();
    }
    if (type == "box") {
      const Vec3 size = c.vec3("size");
      if (!(size.minCoeff() > 0)) c.fail("size", "every edge must be positive");
      shape = make_box(0.5 * size);
    } else if (type == "sphere") {
      shape = make_sphere(c.positive("radius", 0.5));
    } else if (type == "capsule") {
      const double length = c.number_in("length", 1.0, 0.0, kInf, false, true);
      shape = make_capsule(0.5 * length, c.positive("radius", 0.1));
    } else if (type == "torus") {
      const double R = c.positive("major_radius", 0.5), r = c.positive("minor_radius", 0.15);
      if (!(r < R)) c.fail("minor_radius", "must be smaller than major_radius");
      shape = make_torus(R, r);
    } else {
      const std::filesystem::path p = c.string("file");
      const std::filesystem::path file = p.is_absolute() ? p : scene_file.parent_path() / p;
      LevelSetOptions o;
      o.voxel_size = c.positive("voxel_size", o.voxel_size);
      o.half_width_voxels = c.number_in("band_voxels", o.half_width_voxels, 1.0, 100.0, false, false);
      if (c.has("memory_budget_mib"))
        o.memory_budget_bytes = c.positive("memory_budget_mib", 1024) * 1024.0 * 1024.0;
      TriMesh mesh;
      try {
        mesh = read_surface_mesh(file);
      } catch (const MeshError& e) {
        c.fail("file", e.what());
      }
      for (int i = 0; i < mesh.vertices.rows(); ++i)
        mesh.vertices.row(i) = scale.cwiseProduct(mesh.vertices.row(i).transpose()).transpose();
      try {
        shape = make_mesh_level_set(mesh.vertices, mesh.triangles, o);
      } catch (const std::exception& e) {  // a bad surface, or the level-set module missing
        c.fail("", "mesh collider '" + name + "' (" + file.string() + "): " + e.what());
      }
    }
  }
  ColliderMotion motion = parse_motion(c.optional_object("motion"), pose);
  c.finish();
  return std::make_shared<Collider>(name, shape, std::move(motion), friction);
}

}  // namespace

std::shared_ptr<const PenaltyContactSystem> build_contact(const nlohmann::json& colliders,
                                                          const ContactParameters& params,
                                                          const std::filesystem::path& scene_file) {
  if (colliders.empty()) return nullptr;
  nlohmann::json wrapper = {{"colliders", colliders}};
  JsonObject root(wrapper, "", scene_file.string());
  ColliderList list;
  const auto objects = root.objects("colliders");
  for (size_t i = 0; i < objects.size(); ++i) list.push_back(parse_collider(objects[i], i, scene_file));
  return std::make_shared<PenaltyContactSystem>(std::move(list), params);
}

}  // namespace impulse
