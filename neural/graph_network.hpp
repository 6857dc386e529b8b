#pragma once
// Encode-process over a MeshGraph (paper eqs. 1-3), shared by MomentumGNN and
// MeshGraphNets:
//   r_i = f_enc_node(node features),  s_ij = f_enc_edge(edge features)
//   per layer l:  m_ij = f_edge^l(s_ij, r_i, r_j [, geometry_ij])      (eq. 1 / 20)
//                 s_ij <- s_ij + m_ij                                   (eq. 2)
//                 r_i  <- r_i + f_vertex^l(r_i, sum_j m_ij)             (eq. 3)
// with messages aggregated at the receiver i of directed edge (i, j). The
// first linear map of f_edge is split by input block (W_s s + W_r r_i + W_t r_j
// + W_g g), which is the same product as on the concatenation, computed with the
// node terms once per node instead of once per edge.
#include "neural/mesh_graph.hpp"
#include "neural/network_weights.hpp"
#include "sim/grouped_lists.hpp"

namespace impulse {

class GraphNetwork {
 public:
  GraphNetwork(const NetworkWeights& weights, const MeshGraph& graph);

  /// node_features: #V x n (normalized); edge_features: 2E x e (normalized, directed).
  void encode(const MatrixF& node_features, const MatrixF& edge_features);
  /// Runs layer l; geometry: 2E x g extra edge inputs (empty for g = 0).
  void process(int l, const MatrixF& geometry);
  /// max(s_ij, s_ji) per undirected edge (eqs. 15 and 17), for edges [begin,
  /// end) into those rows of *out (sized E x H by the caller), on the calling
  /// thread (MomentumGNN's decoder runs it per block of its rows).
  void pooled_rows(long begin, long end, MatrixF* out, StageTimes& stages) const;

  const MatrixF& nodes() const { return R_; }
  const MatrixF& edges() const { return S_; }
  /// Floating-point operations of encode + all layers (matrix products only).
  double flops() const { return flops_; }
  void reset_flops() { flops_ = 0; }
  /// Where encode and process add their time (null: not timed).
  void set_times(NeuralPhaseTimes* times) { times_ = times; }

 private:
  void project_nodes(int l);
  void project_rows(int l, long begin, long end, StageTimes& stages);
  void send_messages(const NetworkLayer& L, const MatrixF& geometry);
  void aggregate_rows(long begin, long end, StageTimes& stages);
  void update_nodes(int l);

  const NetworkWeights& w_;
  const MeshGraph& g_;
  std::vector<Linear> node_projection_;  // per layer: [W_r; W_t] (2H x H)
  GroupedLists<int> incoming_;  // incoming directed edges per node, in increasing edge order
  MatrixF R_, S_;                        // node and directed-edge latents
  MatrixF projection_, message_, aggregate_, node_out_;
  MlpWorkspace workspace_;
  int projected_layer_ = -1;  // the layer whose node projection projection_ holds (-1: none)
  double flops_ = 0;
  NeuralPhaseTimes* times_ = nullptr;
};

}  // namespace impulse
