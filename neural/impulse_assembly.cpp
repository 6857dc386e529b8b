#include "neural/impulse_assembly.hpp"

#include "neural/features.hpp"

namespace impulse {

void ImpulseAssembly::flatten(const std::vector<std::vector<Incidence>>& lists, std::vector<int>* offset,
                          std::vector<Incidence>* flat) {
  offset->assign(1, 0);
  for (const auto& list : lists) {
    flat->insert(flat->end(), list.begin(), list.end());
    offset->push_back(int(flat->size()));
  }
}

ImpulseAssembly::ImpulseAssembly(const MeshGraph& g) {
  std::vector<std::vector<Incidence>> edges(g.nodes), hinges(g.nodes);
  for (size_t e = 0; e < g.edges.size(); ++e)
    for (int s = 0; s < 2; ++s) edges[g.edges[e][s]].push_back({int(e), s});
  for (size_t h = 0; h < g.hinges.size(); ++h)
    for (int k = 0; k < 4; ++k) hinges[g.hinges[h][k]].push_back({int(h), k});
  flatten(edges, &edge_offset_, &edge_incidence_);
  flatten(hinges, &hinge_offset_, &hinge_incidence_);
}

void ImpulseAssembly::assemble(const Positions& edge_impulse, const std::vector<double>& hinge_weight,
                               const std::vector<HingeGradient>& hinge_gradient, Positions* impulse) const {
  const size_t nodes = edge_offset_.size() - 1;
  impulse->resize(Eigen::Index(nodes), 3);
  for_each_index(nodes, [&](size_t i) {
    Eigen::RowVector3d sum = Eigen::RowVector3d::Zero();
    for (int k = edge_offset_[i]; k < edge_offset_[i + 1]; ++k) {
      const Incidence& c = edge_incidence_[k];
      if (c.slot == 0)
        sum += edge_impulse.row(c.item);
      else
        sum -= edge_impulse.row(c.item);
    }
    if (!hinge_weight.empty())
      for (int k = hinge_offset_[i]; k < hinge_offset_[i + 1]; ++k) {
        const Incidence& c = hinge_incidence_[k];
        sum += hinge_weight[c.item] * hinge_gradient[c.item].segment<3>(3 * c.slot).transpose();
      }
    impulse->row(Eigen::Index(i)) = sum;
  });
}

}  // namespace impulse
