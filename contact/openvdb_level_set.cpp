// The mesh level-set module (contact/level_set_module.hpp): the OpenVDB level
// set of contact/mesh_level_set.hpp and the module's entry point, compiled
// into impulse_level_set.so. Only this file includes OpenVDB.
#include <mutex>

#include <openvdb/openvdb.h>
#include <openvdb/tools/MeshToVolume.h>

#include "contact/level_set_module.hpp"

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

/// The narrow band of a surface make_mesh_level_set has checked.
std::unique_ptr<Shape> build_level_set(const Positions& vertices, const TriList& triangles, const LevelSetOptions& o) {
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

const LevelSetApi kApi{kLevelSetApiVersion, int(sizeof(LevelSetApi)), &build_level_set};

}  // namespace
}  // namespace impulse

extern "C" __attribute__((visibility("default"))) const impulse::LevelSetApi* impulse_level_set_api() {
  return &impulse::kApi;
}
