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
//
// A layer is one parallel pass over blocks of directed edges. Each node
// block's update (its message sums, the node MLP, the residual and the next
// layer's node projection) runs on the thread that finishes the last edge
// block holding one of its incoming edges, right after it, while those
// messages are still in cache (with the nodes in bandwidth order,
// neural/vertex_order.hpp, they are a few MB behind the edge front). The
// node block's computation is the same whoever runs it and whenever, so the
// results are bitwise those of an edge pass followed by a node pass.
#include <atomic>
#include <vector>

#include <tbb/enumerable_thread_specific.h>

#include "neural/function_ref.hpp"
#include "neural/mesh_graph.hpp"
#include "neural/message_blocks.hpp"
#include "neural/network_weights.hpp"
#include "sim/grouped_lists.hpp"

namespace impulse {

class GraphNetwork {
 public:
  GraphNetwork(const NetworkWeights& weights, const MeshGraph& graph);

  /// Receives max(s_ij, s_ji) of the undirected edges [e_begin, e_end) (rows
  /// 2e and 2e + 1 of s; eqs. 15 and 17) as soon as a layer has updated them:
  /// e_end - e_begin rows of H floats, valid during the call only. Called on
  /// the edge block's thread, for fixed blocks of kRowBlock / 2 edges, while
  /// those rows of s are still in cache (MomentumGNN decodes them there).
  using PooledEdges = FunctionRef<void(long e_begin, long e_end, const float* pooled, StageTimes& stages)>;

  /// node_features: #V x n (normalized); edge_features: 2E x e (normalized, directed).
  void encode(const MatrixF& node_features, const MatrixF& edge_features);
  /// Runs layer l; geometry: 2E x g extra edge inputs (empty for g = 0);
  /// pooled, where given, receives the layer's pooled edge latents.
  void process(int l, const MatrixF& geometry, PooledEdges pooled = {});

  const MatrixF& nodes() const { return R_; }
  /// The directed edges' latents s (2E x H), in float32 (a copy: with bf16
  /// products they are stored in bf16, see below).
  MatrixF edges() const;
  /// Floating-point operations of encode + all layers (matrix products only).
  double flops() const { return flops_; }
  void reset_flops() { flops_ = 0; }
  /// Where encode and process add their time (null: not timed).
  void set_times(NeuralPhaseTimes* times) { times_ = times; }

 private:
  void project_nodes(int l);
  void project_rows(int l, long begin, long end, MatrixF* into, StageTimes& stages);
  /// Which node blocks wait on which edge blocks (from the graph, once).
  void find_block_dependencies();
  void send_messages(int l, const MatrixF& geometry, PooledEdges pooled);
  /// After edge block k of layer l: the node blocks whose last edge block it was.
  void edge_block_done(int l, long k, StageTimes& stages);
  void prefetch_messages(int i) const;
  /// Message m_d of directed edge d (H floats), while its block is alive.
  const float* message_row(long d) const {
    return messages_.block(d / kRowBlock) + (d % kRowBlock) * w_.latent;
  }
  int edge_blocks_of(long j) const {
    return int(edge_blocks_before_.end(int(j)) - edge_blocks_before_.begin(int(j)));
  }
  void aggregate_rows(long begin, long end, StageTimes& stages);
  void pool_rows(long begin, long end, PooledEdges pooled, StageTimes& stages);
  void encode_edges_in_bf16(const MatrixF& edge_features);
  /// This thread's buffer of at least `floats` floats.
  float* block_buffer(long floats);
  /// Eq. 3 on node block j (nodes [j kRowBlock, (j + 1) kRowBlock)), and
  /// those rows of the next layer's node projection.
  void update_node_block(int l, long j, StageTimes& stages);

  const NetworkWeights& w_;
  const MeshGraph& g_;
  std::vector<Linear> node_projection_;  // per layer: [W_r; W_t] (2H x H)
  GroupedLists<int> incoming_;  // incoming directed edges per node, in increasing edge order
  /// Where the products run in bf16, the edge latents are kept in bf16
  /// (S16_, 2E x H, row-major; S_ unused): the first product of each layer
  /// reads them as they are, and eq. 2 rounds s + m once to bf16. They were
  /// the largest memory traffic at the paper's size (2E x H x 4 bytes read
  /// and written per layer); docs/performance.md, "Edge latents in bf16".
  const bool bf16_edges_;
  MatrixF R_, S_;                        // node and directed-edge latents
  std::vector<uint16_t> S16_;
  MatrixF projection_, aggregate_, node_out_;
  MessageBlocks messages_;  // this layer's m_d, a block per edge block
  MatrixF next_projection_;  // the next layer's, written by the node updates while the edges read projection_
  GroupedLists<int> edge_blocks_before_;    // per node block: the edge blocks holding its incoming edges (none: updated after the pass)
  GroupedLists<int> node_blocks_after_;     // per edge block: the node blocks waiting on it
  std::vector<int> readers_;                // per edge block: how many node blocks wait on it
  std::vector<std::atomic<int>> waiting_;   // per node block: its edge blocks this layer has still to finish
  tbb::enumerable_thread_specific<std::vector<float>> block_buffer_;  // per thread: a block's pooled or encoded edge rows
  MlpWorkspace workspace_;
  int projected_layer_ = -1;  // the layer whose node projection projection_ holds (-1: none)
  double flops_ = 0;
  NeuralPhaseTimes* times_ = nullptr;
};

}  // namespace impulse
