// The Gmsh side of mesh/mesh_generation.hpp (mesh/meshing.hpp): primitives and
// tetrahedralization, run in the mesher module and the mesh reader program.
#include "mesh/memory_guard.hpp"
#include "mesh/meshing.hpp"

#include <cmath>
#include <map>
#include <unordered_map>

#include <gmsh.h>

#include "mesh/gmsh_session.hpp"
#include "sim/mesh_topology.hpp"

namespace impulse {
namespace {


void set_mesh_size(double h) {
  gmsh::option::setNumber("Mesh.MeshSizeMin", h);
  gmsh::option::setNumber("Mesh.MeshSizeMax", h);
  gmsh::option::setNumber("Mesh.MeshSizeFromPoints", 0);
  gmsh::option::setNumber("Mesh.MeshSizeExtendFromBoundary", 0);
  gmsh::option::setNumber("General.NumThreads", 1);  // deterministic meshes
}

/// Nodes used by elements of `type` in the current model, renumbered densely in
/// node-tag order, and the elements (N nodes each).
template <int N>
void extract(int type, Positions* vertices, Eigen::Matrix<int, Eigen::Dynamic, N, Eigen::RowMajor>* elements) {
  std::vector<std::size_t> node_tags, elem_tags, elem_nodes;
  std::vector<double> coords, params;
  gmsh::model::mesh::getNodes(node_tags, coords, params, -1, -1, true, false);
  gmsh::model::mesh::getElementsByType(type, elem_tags, elem_nodes);
  std::map<std::size_t, int> index;
  for (std::size_t t : elem_nodes) index.emplace(t, 0);
  std::unordered_map<std::size_t, std::size_t> coord_of;
  for (std::size_t k = 0; k < node_tags.size(); ++k) coord_of[node_tags[k]] = k;
  vertices->resize(index.size(), 3);
  int next = 0;
  for (auto& [tag, idx] : index) {
    idx = next;
    const std::size_t k = coord_of.at(tag);
    vertices->row(next++) << coords[3 * k], coords[3 * k + 1], coords[3 * k + 2];
  }
  elements->resize(elem_tags.size(), N);
  for (std::size_t e = 0; e < elem_tags.size(); ++e)
    for (int c = 0; c < N; ++c) (*elements)(e, c) = index.at(elem_nodes[N * e + c]);
}

void positively_orient(TetMesh* m) {
  for (int t = 0; t < m->tets.rows(); ++t) {
    Mat3 D;
    for (int k = 0; k < 3; ++k)
      D.col(k) = (m->vertices.row(m->tets(t, k + 1)) - m->vertices.row(m->tets(t, 0))).transpose();
    if (D.determinant() < 0) std::swap(m->tets(t, 2), m->tets(t, 3));
  }
}

/// Rotates Gmsh's x-y construction plane / z axis onto impulse's x-z plane / y
/// axis: (x, y, z) -> (x, z, -y), a proper rotation (keeps orientations).
void z_up_to_y_up(Positions* v) {
  for (int i = 0; i < v->rows(); ++i) {
    const double y = (*v)(i, 1), z = (*v)(i, 2);
    (*v)(i, 1) = z;
    (*v)(i, 2) = -y;
  }
}

std::vector<std::pair<double, double>> hole_centres(const PrimitiveSpec& s) {
  const double sx = s.size.x(), sz = s.size.z();
  const int n = s.holes.count;
  std::vector<std::pair<double, double>> c;
  if (n == 5) {
    c = {{0, 0}, {sx / 4, sz / 4}, {-sx / 4, sz / 4}, {sx / 4, -sz / 4}, {-sx / 4, -sz / 4}};
    return c;
  }
  const int k = static_cast<int>(std::ceil(std::sqrt(double(n))));
  for (int i = 0; i < k && int(c.size()) < n; ++i)
    for (int j = 0; j < k && int(c.size()) < n; ++j)
      c.emplace_back(-sx / 2 + sx * (i + 0.5) / k, -sz / 2 + sz * (j + 0.5) / k);
  return c;
}

int add_hole(const HoleSpec& h, double cx, double cy) {
  if (h.shape == "circle") {
    const int c = gmsh::model::occ::addCircle(cx, cy, 0, h.radius);
    return gmsh::model::occ::addPlaneSurface({gmsh::model::occ::addCurveLoop({c})});
  }
  std::vector<std::pair<double, double>> pts;
  if (h.shape == "square") {
    for (int k = 0; k < 4; ++k) {
      const double a = M_PI / 4 + k * M_PI / 2;
      pts.emplace_back(cx + h.radius * std::cos(a), cy + h.radius * std::sin(a));
    }
  } else {  // five-pointed star
    for (int k = 0; k < 10; ++k) {
      const double r = k % 2 == 0 ? h.radius : h.inner_ratio * h.radius;
      const double a = M_PI / 2 + k * M_PI / 5;
      pts.emplace_back(cx + r * std::cos(a), cy + r * std::sin(a));
    }
  }
  std::vector<int> p, lines;
  for (auto [x, y] : pts) p.push_back(gmsh::model::occ::addPoint(x, y, 0));
  for (size_t k = 0; k < p.size(); ++k)
    lines.push_back(gmsh::model::occ::addLine(p[k], p[(k + 1) % p.size()]));
  return gmsh::model::occ::addPlaneSurface({gmsh::model::occ::addCurveLoop(lines)});
}

/// Builds the primitive's geometry in a fresh Gmsh model.
void build_geometry(const PrimitiveSpec& s) {
  gmsh::model::add("primitive");
  if (s.kind == "box") {
    gmsh::model::occ::addBox(-s.size.x() / 2, -s.size.y() / 2, -s.size.z() / 2, s.size.x(),
                             s.size.y(), s.size.z());
  } else if (s.kind == "sphere") {
    gmsh::model::occ::addSphere(0, 0, 0, s.radius);
  } else if (s.kind == "torus") {
    gmsh::model::occ::addTorus(0, 0, 0, s.major_radius, s.minor_radius);
  } else if (s.kind == "sheet") {
    // Built in the x-y plane with y = -z, then rotated onto x-z.
    const int rect = gmsh::model::occ::addRectangle(-s.size.x() / 2, -s.size.z() / 2, 0,
                                                    s.size.x(), s.size.z());
    if (s.holes.count > 0) {
      gmsh::vectorpair holes, out;
      std::vector<gmsh::vectorpair> map;
      for (auto [cx, cz] : hole_centres(s)) holes.emplace_back(2, add_hole(s.holes, cx, -cz));
      gmsh::model::occ::cut({{2, rect}}, holes, out, map);
    }
  } else {
    throw MeshError("unknown primitive '" + s.kind + "'");
  }
  gmsh::model::occ::synchronize();
}

double measure(const PrimitiveSpec& s, int dim) {
  if (s.kind == "box") return dim == 3 ? s.size.prod()
                                       : 2 * (s.size.x() * s.size.y() + s.size.y() * s.size.z() +
                                              s.size.x() * s.size.z());
  if (s.kind == "sphere") return dim == 3 ? 4.0 / 3 * M_PI * std::pow(s.radius, 3)
                                          : 4 * M_PI * s.radius * s.radius;
  if (s.kind == "torus") return dim == 3 ? 2 * M_PI * M_PI * s.major_radius * s.minor_radius * s.minor_radius
                                         : 4 * M_PI * M_PI * s.major_radius * s.minor_radius;
  return s.size.x() * s.size.z();
}

/// Generates at the requested resolution, or searches the edge length that
/// gives the requested vertex count (vertex count scales like h^-dim).
template <typename Mesh, typename Generate>
Mesh generate_to_spec(const PrimitiveSpec& s, int dim, Generate generate) {
  const double per_h = dim == 3 ? kVolumePerVertex : kAreaPerVertex;
  if (s.resolution > 0) {
    require_mesh_memory(measure(s, dim) / (per_h * std::pow(s.resolution, dim)),
                        "a " + s.kind + " at resolution " + std::to_string(s.resolution) + " m");
    return generate(s.resolution);
  }
  if (s.vertex_count <= 0) throw MeshError("a primitive needs a resolution or a vertex_count");
  require_mesh_memory(s.vertex_count, "a " + s.kind + " of " + std::to_string(s.vertex_count) + " vertices");
  const double per_vertex = dim == 3 ? 0.1 : 0.43;  // volume (area) per vertex in units of h^dim
  double h = std::pow(measure(s, dim) / (per_vertex * s.vertex_count), 1.0 / dim);
  Mesh best = generate(h);
  for (int it = 0; it < 8; ++it) {
    const double n = best.vertices.rows();
    if (std::abs(n - s.vertex_count) <= 0.03 * s.vertex_count) break;
    h *= std::pow(n / s.vertex_count, 1.0 / dim);
    Mesh m = generate(h);
    if (std::abs(m.vertices.rows() - s.vertex_count) < std::abs(n - s.vertex_count)) best = m;
  }
  return best;
}

/// One Gmsh meshing of the primitive at size h in `dim` dimensions: its nodes
/// and its elements of Gmsh element type `type` (N vertices each), read out
/// before the session ends.
template <int N>
void mesh_in_gmsh(const PrimitiveSpec& spec, double h, int dim, int type, Positions* vertices,
                  Eigen::Matrix<int, Eigen::Dynamic, N, Eigen::RowMajor>* elements) {
  GmshSession session;
  build_geometry(spec);
  set_mesh_size(h);
  gmsh::model::mesh::generate(dim);
  extract<N>(type, vertices, elements);
}

}  // namespace

namespace meshing {

TetMesh generate_tet_primitive(const PrimitiveSpec& spec) {
  if (spec.kind == "sheet") throw MeshError("a sheet has no volume; use it for a shell");
  return generate_to_spec<TetMesh>(spec, 3, [&](double h) {
    TetMesh m;
    mesh_in_gmsh<4>(spec, h, 3, 4, &m.vertices, &m.tets);
    if (spec.kind == "torus") z_up_to_y_up(&m.vertices);
    positively_orient(&m);
    if (m.tets.rows() == 0) throw MeshError("Gmsh produced no tetrahedra for the " + spec.kind);
    return m;
  });
}

TriMesh generate_surface_primitive(const PrimitiveSpec& spec) {
  return generate_to_spec<TriMesh>(spec, 2, [&](double h) {
    TriMesh m;
    mesh_in_gmsh<3>(spec, h, 2, 2, &m.vertices, &m.triangles);
    if (spec.kind == "sheet" || spec.kind == "torus") z_up_to_y_up(&m.vertices);
    orient_consistently(&m, spec.kind);
    if (spec.kind == "sheet") {  // normal along +y
      const Vec3 n = (m.vertices.row(m.triangles(0, 1)) - m.vertices.row(m.triangles(0, 0)))
                         .cross(m.vertices.row(m.triangles(0, 2)) - m.vertices.row(m.triangles(0, 0)));
      if (n.y() < 0) m.triangles.col(1).swap(m.triangles.col(2));
    }
    return m;
  });
}

TetMesh tetrahedralize_surface(const TriMesh& surface, double tet_size, const std::string& label) {
  if (!is_closed_manifold(surface.triangles))
    throw MeshError(label + ": the surface is open or non-manifold; a solid needs a closed, "
                            "manifold surface to tetrahedralize");
  GmshSession session;
  gmsh::model::add("surface");
  const int s = gmsh::model::addDiscreteEntity(2);
  std::vector<std::size_t> tags(surface.vertices.rows());
  std::vector<double> coords(surface.vertices.size());
  for (int i = 0; i < surface.vertices.rows(); ++i) {
    tags[i] = i + 1;
    for (int c = 0; c < 3; ++c) coords[3 * i + c] = surface.vertices(i, c);
  }
  std::vector<std::size_t> nodes(surface.triangles.size());
  for (int t = 0; t < surface.triangles.rows(); ++t)
    for (int c = 0; c < 3; ++c) nodes[3 * t + c] = surface.triangles(t, c) + 1;
  if (tet_size > 0) {
    const Vec3 extent = surface.vertices.colwise().maxCoeff() - surface.vertices.colwise().minCoeff();
    require_mesh_memory(extent.prod() / (kVolumePerVertex * std::pow(tet_size, 3)),
                        label + ": tetrahedralizing at tet_size " + std::to_string(tet_size) + " m");
  }
  TetMesh m;
  try {
    gmsh::model::mesh::addNodes(2, s, tags, coords);
    gmsh::model::mesh::addElementsByType(s, 2, {}, nodes);
    const int loop = gmsh::model::geo::addSurfaceLoop({s});
    gmsh::model::geo::addVolume({loop});
    gmsh::model::geo::synchronize();
    if (tet_size > 0) {
      gmsh::option::setNumber("Mesh.MeshSizeMax", tet_size);
      gmsh::option::setNumber("Mesh.MeshSizeExtendFromBoundary", 0);
    }
    gmsh::option::setNumber("General.NumThreads", 1);
    gmsh::model::mesh::generate(3);
    extract<4>(4, &m.vertices, &m.tets);
  } catch (const std::exception& e) {
    throw MeshError(label + ": Gmsh could not tetrahedralize the surface (" + e.what() + ")");
  } catch (...) {
    throw MeshError(label + ": Gmsh could not tetrahedralize the surface");
  }
  if (m.tets.rows() == 0) throw MeshError(label + ": Gmsh produced no tetrahedra");
  positively_orient(&m);
  return m;
}

}  // namespace meshing
}  // namespace impulse
