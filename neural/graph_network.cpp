#include "neural/graph_network.hpp"

#include <tbb/parallel_for.h>

#include "sim/phase_clock.hpp"

namespace impulse {

GraphNetwork::GraphNetwork(const NetworkWeights& weights, const MeshGraph& graph)
    : w_(weights), g_(graph) {}

void GraphNetwork::encode(const MatrixF& node_features, const MatrixF& edge_features) {
  w_.node_encoder.apply(node_features, &R_, &scratch_, times_);
  w_.edge_encoder.apply(edge_features, &S_, &scratch_, times_);
  flops_ += w_.node_encoder.flops(node_features.rows()) + w_.edge_encoder.flops(edge_features.rows());
}

void GraphNetwork::process(int l, const MatrixF& geometry) {
  const NetworkLayer& L = w_.layers[l];
  const int H = w_.latent, D = g_.directed_edge_count(), N = g_.nodes;
  const int gdim = L.edge.in() - 3 * H;
  const MatrixF& W = L.edge.hidden.weight;  // H x (3H + g)
  // Node blocks of the first edge-MLP layer, once per node.
  const long ld = W.cols();
  proj_recv_.resize(N, H);
  proj_send_.resize(N, H);
  hidden_.resize(D, H);
  {
    PhaseClock timer(clock(&NeuralPhaseTimes::matmul_ms));
    gemm_xwt(R_.data(), N, H, H, W.data() + H, H, ld, 0.0f, proj_recv_.data(), H);
    gemm_xwt(R_.data(), N, H, H, W.data() + 2 * H, H, ld, 0.0f, proj_send_.data(), H);
    gemm_xwt(S_.data(), D, H, H, W.data(), H, ld, 0.0f, hidden_.data(), H);
    if (gdim > 0) gemm_xwt(geometry.data(), D, gdim, gdim, W.data() + 3 * H, H, ld, 1.0f, hidden_.data(), H);
  }
  flops_ += 2.0 * N * H * 2 * H + 2.0 * D * H * (H + gdim);
  const VectorF& b = L.edge.hidden.bias;
  {
    PhaseClock timer(clock(&NeuralPhaseTimes::gather_scatter_ms));
    tbb::parallel_for(tbb::blocked_range<int>(0, D, 512), [&](const tbb::blocked_range<int>& r) {
      for (int d = r.begin(); d < r.end(); ++d)
        hidden_.row(d) += proj_recv_.row(g_.receiver(d)) + proj_send_.row(g_.sender(d)) + b.transpose();
    });
  }
  {
    PhaseClock timer(clock(&NeuralPhaseTimes::pointwise_ms));
    gelu_inplace(&hidden_);
  }
  {
    PhaseClock timer(clock(&NeuralPhaseTimes::matmul_ms));
    L.edge.output.apply(hidden_, &message_);
  }
  {
    PhaseClock timer(clock(&NeuralPhaseTimes::pointwise_ms));
    L.edge.norm.apply_inplace(&message_);
    S_ += message_;  // eq. 2
  }
  flops_ += L.edge.output.flops(D);

  // Aggregate messages at receivers (each node sums its incident directed edges).
  {
    PhaseClock timer(clock(&NeuralPhaseTimes::gather_scatter_ms));
    node_in_.resize(N, 2 * H);
    node_in_.leftCols(H) = R_;
    node_in_.rightCols(H).setZero();
    for (int d = 0; d < D; ++d) node_in_.row(g_.receiver(d)).tail(H) += message_.row(d);
  }
  L.node.apply(node_in_, &node_out_, &scratch_, times_);
  flops_ += L.node.flops(N);
  PhaseClock timer(clock(&NeuralPhaseTimes::pointwise_ms));
  R_ += node_out_;  // eq. 3
}

void GraphNetwork::pooled_edges(MatrixF* out) const {
  const int E = int(g_.edges.size());
  PhaseClock timer(clock(&NeuralPhaseTimes::gather_scatter_ms));
  out->resize(E, w_.latent);
  tbb::parallel_for(0, E, [&](int e) { out->row(e) = S_.row(2 * e).cwiseMax(S_.row(2 * e + 1)); });
}

}  // namespace impulse
