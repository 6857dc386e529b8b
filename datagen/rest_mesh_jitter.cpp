#include "datagen/rest_mesh_jitter.hpp"

#include <cmath>
#include <vector>

namespace impulse {

double tet_mean_ratio_quality(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  const double volume = (b - a).cross(c - a).dot(d - a) / 6.0;
  const double sum_sq = (b - a).squaredNorm() + (c - a).squaredNorm() + (d - a).squaredNorm() +
                        (c - b).squaredNorm() + (d - b).squaredNorm() + (d - c).squaredNorm();
  const double l_rms = std::sqrt(sum_sq / 6.0);
  return l_rms > 0 ? 6.0 * std::sqrt(2.0) * volume / (l_rms * l_rms * l_rms) : 0.0;
}

namespace {

/// Tets incident to each vertex.
std::vector<std::vector<int>> vertex_tets(const TetList& tets, int vertices) {
  std::vector<std::vector<int>> out(vertices);
  for (int t = 0; t < tets.rows(); ++t)
    for (int k = 0; k < 4; ++k) out[tets(t, k)].push_back(t);
  return out;
}

/// Mean length of the edges from vertex v to the other corners of its tets
/// (each edge counted once per tet that holds it, which weights it by its tets).
double mean_incident_edge(int v, const std::vector<int>& incident, const TetList& tets, const Positions& x) {
  double sum = 0;
  int count = 0;
  for (int t : incident)
    for (int k = 0; k < 4; ++k)
      if (tets(t, k) != v) {
        sum += (x.row(tets(t, k)) - x.row(v)).norm();
        ++count;
      }
  return count ? sum / count : 0.0;
}

double worst_quality(const std::vector<int>& incident, const TetList& tets, const Positions& x) {
  double worst = 1.0;
  for (int t : incident) {
    const auto p = [&](int k) { return Vec3(x.row(tets(t, k)).transpose()); };
    worst = std::min(worst, tet_mean_ratio_quality(p(0), p(1), p(2), p(3)));
  }
  return worst;
}

/// A uniform point in the unit ball: a uniform direction, radius U^(1/3).
Vec3 in_unit_ball(const std::function<double()>& uniform) {
  const double z = 2 * uniform() - 1, phi = 2 * M_PI * uniform(), s = std::sqrt(1 - z * z);
  return std::cbrt(uniform()) * Vec3(s * std::cos(phi), s * std::sin(phi), z);
}

}  // namespace

int jitter_rest_mesh(double amplitude, double min_quality, const TetList& tets,
                     const std::function<double()>& uniform, Positions* rest) {
  const auto incident = vertex_tets(tets, int(rest->rows()));
  int moved = 0;
  for (int v = 0; v < rest->rows(); ++v) {
    const Vec3 offset = amplitude * mean_incident_edge(v, incident[v], tets, *rest) * in_unit_ball(uniform);
    const Vec3 before = rest->row(v).transpose();
    rest->row(v) = (before + offset).transpose();
    if (worst_quality(incident[v], tets, *rest) < min_quality) rest->row(v) = before.transpose();
    else ++moved;
  }
  return moved;
}

}  // namespace impulse
