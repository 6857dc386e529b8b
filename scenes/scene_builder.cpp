#include "scenes/scene_builder.hpp"

#include <Eigen/Geometry>

#include "scenes/collider_builder.hpp"
#include "scene_format/initial_deformation.hpp"
#include "io/json_reader.hpp"
#include "mesh/mesh_cache.hpp"
#include "mesh/mesh_generation.hpp"
#include "mesh/surface_mesh_io.hpp"
#include "sim/diagnostics.hpp"
#include "sim/model_builder.hpp"

namespace impulse {
namespace {

std::string lower_extension(const std::filesystem::path& p) {
  std::string e = p.extension().string();
  for (char& c : e) c = static_cast<char>(std::tolower(c));
  return e;
}

[[noreturn]] void fail(const SceneSpec& s, const std::string& path, const std::string& msg) {
  throw SceneError(s.file.string() + ": " + path + ": " + msg);
}

/// Loads the mesh of a body (rest shape before its transform).
void load_mesh(const SceneSpec& scene, const BodySpec& b, Positions* vertices, TetList* tets,
               TriList* triangles) {
  const std::string where = b.path + ".mesh";
  try {
    if (b.mesh.primitive) {
      if (b.kind == BodyKind::Solid) {
        const TetMesh m = cached_tet_primitive(*b.mesh.primitive);
        *vertices = m.vertices;
        *tets = m.tets;
      } else {
        const TriMesh m = cached_surface_primitive(*b.mesh.primitive);
        *vertices = m.vertices;
        *triangles = m.triangles;
      }
      return;
    }
    const bool msh = lower_extension(b.mesh.file) == ".msh";
    if (b.kind == BodyKind::Solid && msh) {
      const TetMesh m = cached_msh_tet_mesh(b.mesh.file);
      *vertices = m.vertices;
      *tets = m.tets;
    } else if (b.kind == BodyKind::Solid) {
      TriMesh surface = read_surface_mesh(b.mesh.file);
      const TetMesh m = tetrahedralize_surface(surface, b.mesh.tet_size, b.mesh.file.string());
      *vertices = m.vertices;
      *tets = m.tets;
    } else {
      if (msh) fail(scene, where + ".file", "a shell needs a surface mesh (obj, ply, stl, ...)");
      TriMesh m = read_surface_mesh(b.mesh.file);
      orient_consistently(&m, b.mesh.file.string());
      *vertices = m.vertices;
      *triangles = m.triangles;
    }
  } catch (const MeshError& e) {
    fail(scene, where, e.what());
  }
}

std::vector<int> select_pins(const SceneSpec& scene, const PinSpec& p, const Positions& x) {
  std::vector<int> ids = p.vertices;
  for (int v : ids)
    if (v >= x.rows())
      fail(scene, p.path + ".vertices",
           "vertex " + std::to_string(v) + " is outside [0, " + std::to_string(x.rows()) + ")");
  if (p.box) {
    for (int i = 0; i < x.rows(); ++i) {
      const Vec3 q = x.row(i).transpose();
      if ((q.array() >= p.box->first.array()).all() && (q.array() <= p.box->second.array()).all())
        ids.push_back(i);
    }
    if (ids.empty()) fail(scene, p.path + ".box", "the box contains no vertex of the body");
  }
  for (const Vec3& q : p.nearest) {
    int best = 0;
    (x.rowwise() - q.transpose()).rowwise().squaredNorm().minCoeff(&best);
    ids.push_back(best);
  }
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  return ids;
}

}  // namespace

BuiltScene build_scene(const SceneSpec& spec) {
  ModelBuilder builder;
  builder.set_time_step(spec.dt);
  builder.set_gravity(spec.gravity);
  builder.set_contact(build_contact(spec.colliders, spec.contact, spec.file));
  std::vector<Positions> initial_positions;
  BuiltScene out;
  for (size_t bi = 0; bi < spec.bodies.size(); ++bi) {
    const BodySpec& b = spec.bodies[bi];
    Positions rest;
    TetList tets;
    TriList tris;
    load_mesh(spec, b, &rest, &tets, &tris);
    for (int i = 0; i < rest.rows(); ++i)
      rest.row(i) = b.transform.apply(rest.row(i).transpose()).transpose();
    const int body = b.kind == BodyKind::Solid ? builder.add_solid(b.name, rest, tets, b.solid)
                                               : builder.add_shell(b.name, rest, tris, b.shell);
    Positions x = rest;
    const Vec3 centre = 0.5 * (rest.colwise().minCoeff() + rest.colwise().maxCoeff()).transpose();
    apply_deformation(b.deformation, centre, &x);
    for (const PinSpec& p : b.pins) {
      const std::vector<int> ids = select_pins(spec, p, rest);
      Positions anchors(ids.size(), 3);
      for (size_t k = 0; k < ids.size(); ++k) anchors.row(k) = x.row(ids[k]);
      builder.add_pins(body, ids, p.motion, &anchors);
    }
    initial_positions.push_back(x);
    std::vector<std::string> energies;
    if (b.kind == BodyKind::Solid) energies = {"neo_hookean"};
    else if (b.shell.bending_scale > 0) energies = {"stvk_membrane", "discrete_shell_bending"};
    else energies = {"stvk_membrane"};
    out.body_energies.push_back(energies);
  }
  try {
    out.model = builder.build();
  } catch (const ModelError& e) {
    const std::string msg = e.what();
    // Name the JSON path of the body the message is about.
    for (const BodySpec& b : spec.bodies)
      if (msg.find("body '" + b.name + "'") != std::string::npos) fail(spec, b.path, msg);
    throw SceneError(spec.file.string() + ": " + msg);
  }
  out.initial = out.model.rest_state();
  const Model& m = out.model;
  for (size_t bi = 0; bi < spec.bodies.size(); ++bi) {
    const Body& body = m.bodies()[bi];
    const BodySpec& b = spec.bodies[bi];
    out.initial.x.middleRows(body.first_vertex, body.vertex_count) = initial_positions[bi];
    const Vec3 com = center_of_mass(m.masses(), out.initial.x, body.first_vertex,
                                    body.first_vertex + body.vertex_count);
    for (int i = body.first_vertex; i < body.first_vertex + body.vertex_count; ++i)
      out.initial.v.row(i) =
          (b.linear_velocity + b.angular_velocity.cross(out.initial.x.row(i).transpose() - com))
              .transpose();
  }
  // Pinned vertices start at their anchors with the pin's velocity at t = 0.
  for (const PinGroup& g : m.pin_groups())
    for (size_t k = 0; k < g.vertices.size(); ++k) {
      const int v = g.vertices[k];
      const Vec3 p = g.anchors.row(k).transpose();
      out.initial.v.row(v) =
          (g.motion.linear_velocity + g.motion.angular_velocity.cross(p - g.motion.pivot)).transpose();
    }
  out.spec = spec;
  return out;
}

BuiltScene load_scene(const std::filesystem::path& file) {
  return build_scene(parse_scene_file(file));
}

}  // namespace impulse
