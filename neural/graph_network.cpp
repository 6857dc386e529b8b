#include "neural/graph_network.hpp"

#include <algorithm>

#include "neural/bf16.hpp"
#include "neural/fixed_width.hpp"
#include "sim/library_threads.hpp"

namespace impulse {
namespace {

/// How many nodes ahead aggregate_rows asks for the message rows it will sum.
constexpr long kPrefetchNodesAhead = 2;

static_assert(kRowBlock % 2 == 0, "edge blocks must hold whole undirected edges (rows 2e and 2e + 1) for the pooling");

/// Columns H .. 3H of the message MLP's first weight, W_r and W_t (each H x H),
/// stacked into one 2H x H matrix, so that both node projections are one
/// product (in bf16 when the layer's products are).
Linear node_projection_weight(const Linear& first, int H) {
  Linear w;
  w.weight.resize(2 * H, H);
  w.weight.topRows(H) = first.weight.middleCols(H, H);
  w.weight.bottomRows(H) = first.weight.middleCols(2 * H, H);
  w.bias = VectorF::Zero(2 * H);
  if (!first.weight_bf16.empty()) w.use_bf16();
  return w;
}

/// Whether the network keeps its edge latents in bf16: where its products run
/// in bf16 (the layers hold bf16 weights and the CPU runs them).
bool stores_edges_in_bf16(const NetworkWeights& w) {
  return !w.layers.empty() && !w.layers[0].edge.hidden.weight_bf16.empty() && w.latent % 2 == 0 &&
         bf16_products_supported();
}

}  // namespace

GraphNetwork::GraphNetwork(const NetworkWeights& weights, const MeshGraph& graph)
    : w_(weights), g_(graph), bf16_edges_(stores_edges_in_bf16(weights)) {
  // The row-blocked kernels call their products from every TBB thread; where a
  // product falls back to OpenBLAS (neural/matrix_product.hpp), a multi-threaded
  // OpenBLAS would start its own threads inside each call (at latent 128 that
  // made the Armadillo step 1.4x slower than one BLAS thread per block). The
  // impulse program sets this at start; the Python module and the benchmarks get it here.
  use_single_threaded_blas();
  for (const NetworkLayer& L : w_.layers) node_projection_.push_back(node_projection_weight(L.edge.hidden, w_.latent));
  // Incoming directed edges of every node, in increasing edge order (a counting
  // sort), so that each node sums its messages in the same order as a serial
  // loop over the edges would, whatever the thread count (sim/grouped_lists.hpp).
  incoming_ = group_by_key<int>(
      g_.nodes, g_.directed_edge_count(), [&](int d) { return g_.receiver(d); }, [](int d) { return d; });
  find_block_dependencies();
}

// Node block j (nodes [j kRowBlock, (j + 1) kRowBlock)) waits on the edge
// blocks (directed edges [k kRowBlock, (k + 1) kRowBlock)) that hold one of
// its incoming edges: edge_blocks_before_[j] of them, listed in
// node_blocks_after_ under each such k.
void GraphNetwork::find_block_dependencies() {
  const long node_blocks = (g_.nodes + kRowBlock - 1) / kRowBlock;
  std::vector<std::pair<int, int>> waits;  // (edge block, node block), each once, by node block
  for (long j = 0; j < node_blocks; ++j) {
    std::vector<int> blocks;
    for (long i = j * kRowBlock; i < std::min<long>(g_.nodes, (j + 1) * kRowBlock); ++i)
      for (const int* d = incoming_.begin(int(i)); d != incoming_.end(int(i)); ++d) blocks.push_back(int(*d / kRowBlock));
    std::sort(blocks.begin(), blocks.end());
    blocks.erase(std::unique(blocks.begin(), blocks.end()), blocks.end());
    for (int k : blocks) waits.push_back({k, int(j)});
  }
  const int W = int(waits.size());
  edge_blocks_before_ = group_by_key<int>(
      int(node_blocks), W, [&](int w) { return waits[size_t(w)].second; }, [&](int w) { return waits[size_t(w)].first; });
  const long edge_blocks = (g_.directed_edge_count() + kRowBlock - 1) / kRowBlock;
  node_blocks_after_ = group_by_key<int>(
      int(edge_blocks), W, [&](int w) { return waits[size_t(w)].first; }, [&](int w) { return waits[size_t(w)].second; });
  readers_.resize(size_t(edge_blocks));
  for (long k = 0; k < edge_blocks; ++k)
    readers_[size_t(k)] = int(node_blocks_after_.end(int(k)) - node_blocks_after_.begin(int(k)));
  waiting_ = std::vector<std::atomic<int>>(size_t(node_blocks));
}

void GraphNetwork::encode(const MatrixF& node_features, const MatrixF& edge_features) {
  projected_layer_ = -1;  // R changes: no layer's projection is current
  w_.node_encoder.apply(node_features, &R_, &workspace_, times_);
  if (bf16_edges_) {
    encode_edges_in_bf16(edge_features);
  } else {
    w_.edge_encoder.apply(edge_features, &S_, &workspace_, times_);
  }
  flops_ += w_.node_encoder.flops(node_features.rows()) + w_.edge_encoder.flops(edge_features.rows());
}

// The edge encoder block by block into a per-thread buffer, each block then
// rounded into S16_ (no float32 copy of the 2E x H latents).
void GraphNetwork::encode_edges_in_bf16(const MatrixF& edge_features) {
  const long H = w_.latent, D = edge_features.rows(), k = edge_features.cols();
  S16_.resize(size_t(D) * size_t(H));
  StageTimes stages(times_);
  for_each_row_block(D, [&](long begin, long end) {
    float* rows = block_buffer(kRowBlock * H);
    w_.edge_encoder.apply_rows(edge_features.data() + begin * k, end - begin, rows, &workspace_, stages);
    StageTimes::Scope scope(stages, StageTimes::Pointwise);
    floats_to_bf16(rows, (end - begin) * H, S16_.data() + begin * H);
  });
}

MatrixF GraphNetwork::edges() const {
  if (!bf16_edges_) return S_;
  MatrixF s(g_.directed_edge_count(), w_.latent);
  bf16_to_floats(S16_.data(), long(S16_.size()), s.data());
  return s;
}

float* GraphNetwork::block_buffer(long floats) {
  std::vector<float>& buffer = block_buffer_.local();
  if (long(buffer.size()) < floats) buffer.resize(size_t(floats));  // once per thread and size
  return buffer.data();
}

void GraphNetwork::process(int l, const MatrixF& geometry, PooledEdges pooled) {
  const NetworkLayer& L = w_.layers[l];
  const int H = w_.latent, D = g_.directed_edge_count(), N = g_.nodes;
  const int gdim = L.edge.in() - 3 * H;
  flops_ += 2.0 * N * H * 2 * H + 2.0 * D * H * (H + gdim) + L.edge.output.flops(D) + L.node.flops(N);
  if (projected_layer_ != l) project_nodes(l);
  aggregate_.resize(N, H);
  messages_.start_layer(readers_, kRowBlock * H);
  node_out_.resize(N, L.node.out());
  const bool project_next = l + 1 < int(w_.layers.size());
  if (project_next) next_projection_.resize(N, 2 * H);
  for (size_t j = 0; j < waiting_.size(); ++j) waiting_[j].store(edge_blocks_of(long(j)), std::memory_order_relaxed);
  send_messages(l, geometry, pooled);  // and, as their edges finish, every node block with incoming edges
  StageTimes stages(times_);
  tbb::parallel_for(size_t(0), waiting_.size(), [&](size_t j) {  // node blocks without incoming edges
    if (edge_blocks_of(long(j)) == 0) update_node_block(l, long(j), stages);
  });
  if (project_next) std::swap(projection_, next_projection_);
  projected_layer_ = project_next ? l + 1 : -1;
}

// [r_i W_r^T | r_i W_t^T] for every node i (N x 2H), in parallel row blocks.
void GraphNetwork::project_nodes(int l) {
  projection_.resize(g_.nodes, 2 * w_.latent);
  StageTimes stages(times_);
  for_each_row_block(g_.nodes, [&](long begin, long end) { project_rows(l, begin, end, &projection_, stages); });
  projected_layer_ = l;
}

// Rows [begin, end) of layer l's node projection into *into, from the same
// rows of R. Called on the fixed kRowBlock blocks only (by project_nodes, and
// by the previous layer's node update as soon as a block of R is final), so
// that the products, and their rounding, are the same either way.
void GraphNetwork::project_rows(int l, long begin, long end, MatrixF* into, StageTimes& stages) {
  StageTimes::Scope scope(stages, StageTimes::Matmul);
  const long H = w_.latent;
  node_projection_[l].product(R_.data() + begin * H, end - begin, H, 0, H, 0.0f, into->data() + begin * 2 * H, 2 * H);
}

// Eqs. 1/20 and 2, one fused pass per block of directed edges d = (i <- j):
// h = s_d W_s^T + g_d W_g^T + [r_i W_r^T] + [r_j W_t^T], then the MLP's bias,
// GELU, output product and LayerNorm give m_d, and s_d <- s_d + m_d.
void GraphNetwork::send_messages(int l, const MatrixF& geometry, PooledEdges pooled) {
  const NetworkLayer& L = w_.layers[l];
  const long H = w_.latent, gdim = L.edge.in() - 3 * H, D = g_.directed_edge_count();
  const Linear& W = L.edge.hidden;  // H x (3H + g): column blocks W_s, W_r, W_t, W_g
  auto pre_activation = [&](long begin, long end, float* h, StageTimes& stages) {
    const long n = end - begin;
    {
      StageTimes::Scope scope(stages, StageTimes::Matmul);
      const bool next_is_full = n == kRowBlock && end + kRowBlock <= D;  // the next call's shape, on most threads
      if (bf16_edges_) {
        W.product(S16_.data() + begin * H, n, H, 0, H, 0.0f, h, H, next_is_full ? S16_.data() + end * H : nullptr);
      } else {
        W.product(S_.data() + begin * H, n, H, 0, H, 0.0f, h, H, next_is_full ? S_.data() + end * H : nullptr);
      }
      if (gdim > 0) W.product(geometry.data() + begin * gdim, n, gdim, 3 * H, gdim, 1.0f, h, H);
    }
    StageTimes::Scope scope(stages, StageTimes::Gather);
    with_fixed_width(H, [&](auto width) {
      constexpr int W = decltype(width)::value;
      const float* p = projection_.data();
      for (long d = begin; d < end; ++d)
        RowArray<W>(h + (d - begin) * H, H) += ConstRowArray<W>(p + g_.receiver(int(d)) * 2 * H, H) +
                                               ConstRowArray<W>(p + g_.sender(int(d)) * 2 * H + H, H);
    });
  };
  StageTimes stages(times_);
  for_each_row_block(g_.directed_edge_count(), [&](long begin, long end) {
    const long k = begin / kRowBlock, n = end - begin;
    float* m = messages_.take(k);
    L.edge.apply_block(n, [&](float* h) { pre_activation(begin, end, h, stages); }, m, &workspace_, stages);
    {
      StageTimes::Scope scope(stages, StageTimes::Pointwise);
      if (bf16_edges_) {  // eq. 2
        add_into_bf16(m, n * H, S16_.data() + begin * H);
      } else {
        S_.middleRows(begin, n) += Eigen::Map<const MatrixF>(m, n, H);
      }
    }
    if (pooled) pool_rows(begin / 2, end / 2, pooled, stages);  // blocks start at even rows: whole edges
    edge_block_done(l, k, stages);
  });
}

// The thread whose edge block brings a node block's count to zero updates it:
// the acquire-release decrement makes every other block's messages visible.
void GraphNetwork::edge_block_done(int l, long k, StageTimes& stages) {
  if (readers_[size_t(k)] == 0) messages_.finished_reading(k);  // no node reads these messages
  for (const int* j = node_blocks_after_.begin(int(k)); j != node_blocks_after_.end(int(k)); ++j)
    if (waiting_[size_t(*j)].fetch_sub(1, std::memory_order_acq_rel) == 1) update_node_block(l, *j, stages);
}

// The message rows node i will read, requested from memory ahead of its
// sum: half of a node's incoming edges (those (c, i), c < i, of the
// lexicographic order) lie anywhere in message_ in a mesh's own numbering
// (within the bandwidth in the network's order), and without the hint each
// such row waited for memory in turn (docs/performance.md, "Stage times from
// one block in 32 ...", "Message rows prefetched").
void GraphNetwork::prefetch_messages(int i) const {
  const long H = w_.latent;
  for (const int* d = incoming_.begin(i); d != incoming_.end(i); ++d) {
    const char* row = reinterpret_cast<const char*>(message_row(*d));
    for (long byte = 0; byte < H * long(sizeof(float)); byte += 64) __builtin_prefetch(row + byte);
  }
}

// sum_j m_ij at receivers [begin, end) (rows of aggregate_), each node over
// its incoming edges in edge order.
void GraphNetwork::aggregate_rows(long begin, long end, StageTimes& stages) {
  StageTimes::Scope scope(stages, StageTimes::Gather);
  const long H = w_.latent;
  with_fixed_width(H, [&](auto width) {
    constexpr int W = decltype(width)::value;
    for (long i = begin; i < end; ++i) {
      if (i + kPrefetchNodesAhead < end) prefetch_messages(int(i + kPrefetchNodesAhead));
      RowArray<W> sum(aggregate_.data() + i * H, H);
      sum.setZero();
      for (const int* d = incoming_.begin(int(i)); d != incoming_.end(int(i)); ++d)
        sum += ConstRowArray<W>(message_row(*d), H);
    }
  });
}

// Eq. 3 on one node block: r_i <- r_i + f_vertex(r_i, sum_j m_ij), the
// concatenation's product as the sum of its two column blocks; then, as these
// rows of R are final, the same rows of the next layer's node projection.
void GraphNetwork::update_node_block(int l, long j, StageTimes& stages) {
  const NetworkLayer& L = w_.layers[l];
  const long begin = j * kRowBlock, end = std::min<long>(g_.nodes, begin + kRowBlock);
  const long H = w_.latent, n = end - begin;
  const Linear& W = L.node.hidden;  // H x 2H: column blocks for r_i and for the sum
  L.node.apply_block(
      n,
      [&](float* h) {
        aggregate_rows(begin, end, stages);
        for (const int* k = edge_blocks_before_.begin(int(j)); k != edge_blocks_before_.end(int(j)); ++k)
          messages_.finished_reading(*k);
        StageTimes::Scope scope(stages, StageTimes::Matmul);
        W.product(R_.data() + begin * H, n, H, 0, H, 0.0f, h, H);
        W.product(aggregate_.data() + begin * H, n, H, H, H, 1.0f, h, H);
      },
      node_out_.data() + begin * node_out_.cols(), &workspace_, stages);
  {
    StageTimes::Scope scope(stages, StageTimes::Pointwise);
    R_.middleRows(begin, n) += node_out_.middleRows(begin, n);
  }
  if (l + 1 < int(w_.layers.size())) project_rows(l + 1, begin, end, &next_projection_, stages);
}

// max(s_ij, s_ji) for undirected edges [begin, end), eqs. 15 and 17, from
// rows of S_ the calling block has just updated, handed to `pooled` from a
// per-thread buffer: pooling in the decoder read all of S_ again per layer,
// and writing the pooled rows out for it cost as much in its products
// (docs/performance.md, "Stage times from one block in 32, the stretch head
// in the edge pass").
void GraphNetwork::pool_rows(long begin, long end, PooledEdges pooled, StageTimes& stages) {
  const long H = w_.latent;
  float* buffer = block_buffer((kRowBlock / 2 + 1) * H);  // the last row: room for a row of s_ji
  float* other = buffer + (kRowBlock / 2) * H;
  {
    StageTimes::Scope scope(stages, StageTimes::Gather);
    with_fixed_width(H, [&](auto width) {
      constexpr int W = decltype(width)::value;
      for (long e = begin; e < end; ++e) {
        RowArray<W> row(buffer + (e - begin) * H, H);
        if (bf16_edges_) {  // the max of two bf16 numbers, exactly, in float
          bf16_to_floats(S16_.data() + 2 * e * H, H, row.data());
          bf16_to_floats(S16_.data() + (2 * e + 1) * H, H, other);
          row = row.max(ConstRowArray<W>(other, H));
        } else {
          row = ConstRowArray<W>(S_.data() + 2 * e * H, H).max(ConstRowArray<W>(S_.data() + (2 * e + 1) * H, H));
        }
      }
    });
  }
  pooled(begin, end, buffer, stages);
}

}  // namespace impulse
