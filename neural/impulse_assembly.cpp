#include "neural/impulse_assembly.hpp"

namespace impulse {

ImpulseAssembly::ImpulseAssembly(const MeshGraph& g) {
  // Item 2e + s is edge e's end s; item 4h + k is hinge h's vertex k: grouped
  // by vertex, each list in increasing item order, the serial loop's order.
  edges_ = group_by_key<Incidence>(
      g.nodes, g.directed_edge_count(), [&](int i) { return g.edges[size_t(i / 2)][size_t(i % 2)]; },
      [](int i) { return Incidence{i / 2, i % 2}; });
  hinges_ = group_by_key<Incidence>(
      g.nodes, 4 * int(g.hinges.size()), [&](int i) { return g.hinges[size_t(i / 4)][size_t(i % 4)]; },
      [](int i) { return Incidence{i / 4, i % 4}; });
}

void ImpulseAssembly::assemble(const Positions& edge_impulse, const std::vector<double>& hinge_weight,
                               const std::vector<HingeGradient>& hinge_gradient, Positions* impulse) const {
  impulse->resize(Eigen::Index(edges_.lists()), 3);
  for_each_vertex_sum(edge_impulse, hinge_weight, hinge_gradient,
                      [&](size_t i, const Eigen::RowVector3d& sum) { impulse->row(Eigen::Index(i)) = sum; });
}

}  // namespace impulse
