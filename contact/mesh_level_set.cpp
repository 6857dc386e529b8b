#include "contact/mesh_level_set.hpp"

#include <cmath>
#include <mutex>
#include <sstream>

#include <openvdb/openvdb.h>
#include <openvdb/tools/MeshToVolume.h>

#include "sim/mesh_topology.hpp"

namespace impulse {
namespace {

class MeshLevelSet final : public Shape {
 public:
  MeshLevelSet(openvdb::FloatGrid::Ptr grid, double voxel) : grid_(std::move(grid)), h_(voxel) {}
  std::string kind() const override { return "mesh"; }

  DistanceSample sample(const Vec3& p) const override {
    // Voxel centres sit at integer index coordinates (index = world / h).
    const Vec3 u = p / h_;
    const Eigen::Vector3i i0(int(std::floor(u.x())), int(std::floor(u.y())), int(std::floor(u.z())));
    const Vec3 f = u - i0.cast<double>();
    auto acc = grid_->getConstAccessor();
    double c[2][2][2];
    for (int a = 0; a < 2; ++a)
      for (int b = 0; b < 2; ++b)
        for (int d = 0; d < 2; ++d)
          c[a][b][d] = acc.getValue(openvdb::Coord(i0.x() + a, i0.y() + b, i0.z() + d));
    // Trilinear interpolant and its derivatives in index space.
    auto w = [](int bit, double t) { return bit ? t : 1.0 - t; };
    auto dw = [](int bit) { return bit ? 1.0 : -1.0; };
    DistanceSample s;
    Vec3 g = Vec3::Zero();
    Mat3 H = Mat3::Zero();
    for (int a = 0; a < 2; ++a)
      for (int b = 0; b < 2; ++b)
        for (int d = 0; d < 2; ++d) {
          const double v = c[a][b][d];
          const double wx = w(a, f.x()), wy = w(b, f.y()), wz = w(d, f.z());
          s.distance += v * wx * wy * wz;
          g.x() += v * dw(a) * wy * wz;
          g.y() += v * wx * dw(b) * wz;
          g.z() += v * wx * wy * dw(d);
          H(0, 1) += v * dw(a) * dw(b) * wz;
          H(0, 2) += v * dw(a) * wy * dw(d);
          H(1, 2) += v * wx * dw(b) * dw(d);
        }
    H(1, 0) = H(0, 1);
    H(2, 0) = H(0, 2);
    H(2, 1) = H(1, 2);
    s.gradient = g / h_;
    s.hessian = H / (h_ * h_);
    return s;
  }

 private:
  openvdb::FloatGrid::Ptr grid_;
  double h_;
};

double surface_area(const Positions& v, const TriList& f) {
  double a = 0;
  for (int t = 0; t < f.rows(); ++t)
    a += 0.5 * (v.row(f(t, 1)) - v.row(f(t, 0))).cross(v.row(f(t, 2)) - v.row(f(t, 0))).norm();
  return a;
}

}  // namespace

double estimate_level_set_bytes(double area, const LevelSetOptions& o) {
  // Active voxels ~ area / h^2 * (2 * half width); ~8 bytes per voxel with tree overhead.
  return area / (o.voxel_size * o.voxel_size) * 2.0 * o.half_width_voxels * 8.0;
}

std::unique_ptr<Shape> make_mesh_level_set(const Positions& vertices, const TriList& triangles,
                                           const LevelSetOptions& o) {
  if (!is_closed_manifold(triangles))
    throw std::invalid_argument("the surface is open or non-manifold; a mesh collider needs a "
                                "closed, manifold surface");
  if (!(o.voxel_size > 0) || !std::isfinite(o.voxel_size))
    throw std::invalid_argument("voxel_size must be positive");
  const double bytes = estimate_level_set_bytes(surface_area(vertices, triangles), o);
  if (bytes > o.memory_budget_bytes) {
    std::ostringstream os;
    os << "voxel_size " << o.voxel_size << " m would need about " << bytes / (1024.0 * 1024.0)
       << " MiB for the level set, more than the budget of "
       << o.memory_budget_bytes / (1024.0 * 1024.0) << " MiB; use a larger voxel_size";
    throw std::invalid_argument(os.str());
  }
  static std::once_flag init;
  std::call_once(init, [] { openvdb::initialize(); });
  std::vector<openvdb::Vec3s> points(vertices.rows());
  for (int i = 0; i < vertices.rows(); ++i)
    points[i] = openvdb::Vec3s(float(vertices(i, 0)), float(vertices(i, 1)), float(vertices(i, 2)));
  std::vector<openvdb::Vec3I> tris(triangles.rows());
  for (int t = 0; t < triangles.rows(); ++t)
    tris[t] = openvdb::Vec3I(triangles(t, 0), triangles(t, 1), triangles(t, 2));
  std::vector<openvdb::Vec4I> quads;
  auto transform = openvdb::math::Transform::createLinearTransform(o.voxel_size);
  auto grid = openvdb::tools::meshToLevelSet<openvdb::FloatGrid>(*transform, points, tris, quads,
                                                                 float(o.half_width_voxels));
  return std::make_unique<MeshLevelSet>(grid, o.voxel_size);
}

}  // namespace impulse
