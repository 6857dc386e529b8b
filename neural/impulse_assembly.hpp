#pragma once
// MomentumGNN's impulse assembly (eqs. 16, 18): the per-vertex sum of the
// stretch impulses w_e grad l_e of its edges and the bend impulses
// w_h grad theta_h of its hinges, in parallel over vertices and deterministic.
//
// Each vertex gathers its terms through its own incidence lists (CSR), its
// edges in increasing edge order and then its hinges in increasing hinge
// order, which is the order in which a serial loop over all edges and then
// all hinges adds them: the sums are bitwise those of that loop, whatever the
// thread count.
#include <Eigen/Core>
#include <vector>

#include "neural/features.hpp"
#include "neural/mesh_graph.hpp"
#include "sim/dihedral_angle.hpp"
#include "sim/grouped_lists.hpp"

namespace impulse {

class ImpulseAssembly {
 public:
  explicit ImpulseAssembly(const MeshGraph& g);

  /// impulse (nodes x 3) = sum over edges e = (a, b) of +p_e at a and -p_e
  /// at b, plus sum over hinges h of W_h * gradient_h's 3-block of each of its
  /// four vertices. edge_impulse: E x 3 (p_e = w_e grad_{x_a} l_e);
  /// hinge_weight: H (empty for solids); hinge_gradient: H.
  void assemble(const Positions& edge_impulse, const std::vector<double>& hinge_weight,
                const std::vector<HingeGradient>& hinge_gradient, Positions* impulse) const;

  /// The same sums, each passed to use(i, sum) on the thread that made it
  /// (sum: Eigen::RowVector3d), in parallel over vertices: a caller that
  /// only needs each vertex's own impulse (the position update, eq. 19)
  /// does its work in the same parallel pass.
  template <class Use>
  void for_each_vertex_sum(const Positions& edge_impulse, const std::vector<double>& hinge_weight,
                           const std::vector<HingeGradient>& hinge_gradient, Use&& use) const;

 private:
  struct Incidence {
    int item;  // edge or hinge index
    int slot;  // edge: 0 (vertex a, +) or 1 (vertex b, -); hinge: 0..3
  };
  GroupedLists<Incidence> edges_, hinges_;  // per vertex, in increasing item order
};

template <class Use>
void ImpulseAssembly::for_each_vertex_sum(const Positions& edge_impulse, const std::vector<double>& hinge_weight,
                                          const std::vector<HingeGradient>& hinge_gradient, Use&& use) const {
  for_each_index(size_t(edges_.lists()), [&](size_t i) {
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
    use(i, sum);
  });
}

}  // namespace impulse
