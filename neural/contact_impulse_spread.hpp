#pragma once
// Spreading a contact impulse over the vertices around the contact (the
// neural steppers' option contact_spread_rings; docs/neural.md, "Spread
// contact impulses").
//
// The per-vertex contact solves give a contact vertex b a displacement d_b,
// that is an impulse m_b d_b / dt on b alone. Fed back into the network's
// momentum-step target (x_m + d, coupled contact), a displacement that large
// on one vertex reflects it through the layer above: one pass can support a
// contact vertex by at most about h / (g dt^2) vertex weights (h the layer's
// height), and converged passes put the whole support on the few contact
// vertices, with targets inverted (J down to -4 on the tennis ball), which an
// edge-strain network cannot read. Spread over the closed k-ring N_k(b) of b
// (b and the free vertices at most k mesh edges away) in proportion to mass,
//
//     delta_j = sum_{b : j in N_k(b)} m_b d_b / M_b,    M_b = sum_{i in N_k(b)} m_i,
//
// the same impulse keeps the target physical. It keeps the impulse's sum
// exactly (sum_j m_j delta_j = sum_b m_b d_b: the linear momentum the contact
// gives the body) and moves where it acts by at most k edges (its moment, the
// angular momentum it gives, changes by that lever arm), as a contact patch k
// edges wide would. Pinned vertices neither give nor receive.
#include <vector>

#include "neural/mesh_graph.hpp"

namespace impulse {

class ContactImpulseSpread {
 public:
  /// rings >= 1; masses per vertex (kg), as Model::masses().
  ContactImpulseSpread(const MeshGraph& graph, const Eigen::VectorXd& masses, int rings);
  /// The closed k-ring of vertex b (b first), pins included.
  const std::vector<int>& ring(int b) const { return rings_of_[b]; }
  /// delta for displacements d (#V by 3); pinned[i] != 0 marks pinned vertices.
  Positions spread(const Positions& d, const std::vector<char>& pinned) const;

 private:
  Eigen::VectorXd masses_;
  std::vector<std::vector<int>> rings_of_;
};

}  // namespace impulse
