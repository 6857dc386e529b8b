#include "neural/impulse_assembly.hpp"

#include "neural/features.hpp"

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
  const size_t nodes = size_t(edges_.lists());
  impulse->resize(Eigen::Index(nodes), 3);
  for_each_index(nodes, [&](size_t i) {
    Eigen::RowVector3d sum = Eigen::RowVector3d::Zero();
    for (const Incidence* c = edges_.begin(int(i)); c != edges_.end(int(i)); ++c) {
      if (c->slot == 0)
        sum += edge_impulse.row(c->item);
      else
        sum -= edge_impulse.row(c->item);
    }
    if (!hinge_weight.empty())
      for (const Incidence* c = hinges_.begin(int(i)); c != hinges_.end(int(i)); ++c)
        sum += hinge_weight[c->item] * hinge_gradient[c->item].segment<3>(3 * c->slot).transpose();
    impulse->row(Eigen::Index(i)) = sum;
  });
}

}  // namespace impulse
