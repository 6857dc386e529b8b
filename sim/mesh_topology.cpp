#include "sim/mesh_topology.hpp"

#include <map>

namespace impulse {

bool is_closed_manifold(const TriList& triangles) {
  std::map<std::pair<int, int>, int> uses;
  for (int t = 0; t < triangles.rows(); ++t)
    for (int k = 0; k < 3; ++k) {
      const int a = triangles(t, k), b = triangles(t, (k + 1) % 3);
      uses[{std::min(a, b), std::max(a, b)}]++;
    }
  for (const auto& [e, n] : uses)
    if (n != 2) return false;
  return !uses.empty();
}

}  // namespace impulse
