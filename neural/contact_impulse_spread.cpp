#include "neural/contact_impulse_spread.hpp"

#include <stdexcept>

namespace impulse {
namespace {

/// Neighbours of every vertex along the mesh edges.
std::vector<std::vector<int>> adjacency(const MeshGraph& graph) {
  std::vector<std::vector<int>> next(graph.nodes);
  for (const auto& [a, b] : graph.edges) {
    next[a].push_back(b);
    next[b].push_back(a);
  }
  return next;
}

/// Vertices at most `rings` edges from `start` (breadth first, start first).
std::vector<int> closed_ring(const std::vector<std::vector<int>>& next, int start, int rings,
                             std::vector<int>* seen_at) {
  std::vector<int> ring{start};
  (*seen_at)[start] = start;
  for (size_t begin = 0, k = 0; k < size_t(rings); ++k) {
    const size_t end = ring.size();
    for (size_t i = begin; i < end; ++i)
      for (int j : next[ring[i]])
        if ((*seen_at)[j] != start) {
          (*seen_at)[j] = start;
          ring.push_back(j);
        }
    begin = end;
  }
  return ring;
}

}  // namespace

ContactImpulseSpread::ContactImpulseSpread(const MeshGraph& graph, const Eigen::VectorXd& masses, int rings)
    : masses_(masses) {
  if (rings < 1) throw std::invalid_argument("ContactImpulseSpread: rings must be at least 1");
  if (masses.size() != graph.nodes)
    throw std::invalid_argument("ContactImpulseSpread: one mass per graph node expected");
  const auto next = adjacency(graph);
  std::vector<int> seen_at(graph.nodes, -1);
  rings_of_.reserve(graph.nodes);
  for (int b = 0; b < graph.nodes; ++b) rings_of_.push_back(closed_ring(next, b, rings, &seen_at));
}

Positions ContactImpulseSpread::spread(const Positions& d, const std::vector<char>& pinned) const {
  Positions delta = Positions::Zero(d.rows(), 3);
  for (Eigen::Index b = 0; b < d.rows(); ++b) {
    if (pinned[b] || d.row(b).isZero()) continue;
    double ring_mass = 0.0;
    for (int j : rings_of_[b])
      if (!pinned[j]) ring_mass += masses_[j];
    const Eigen::RowVector3d share = masses_[b] * d.row(b) / ring_mass;  // m_b d_b / M_b
    for (int j : rings_of_[b])
      if (!pinned[j]) delta.row(j) += share;
  }
  return delta;
}

}  // namespace impulse
