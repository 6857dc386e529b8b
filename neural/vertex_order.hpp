#pragma once
// The order in which the network steppers number a model's vertices
// (docs/performance.md, "The network steppers in bandwidth order").
//
// A network step reads, per directed edge and layer, the rows of its two
// nodes, and sums, per node, the rows of its incoming edges. With the mesh
// graph's edges in lexicographic order (neural/mesh_graph.hpp), those reads
// are local only where the vertex numbering is: where |i - j| is small over
// the edges (i, j), a node's neighbours' rows are still in cache. Mesh files
// need not number their vertices so (the Armadillo's median |i - j| is 2,205
// of 13,230). So the network steppers renumber every body's vertices in
// reverse Cuthill-McKee order [Cuthill & McKee 1969; George 1971, "Computer
// implementation of the finite element method"] (Boost.Graph's
// cuthill_mckee_ordering, a breadth-first numbering from a pseudo-peripheral
// vertex, reversed), which keeps the numbers of neighbours close (the
// Armadillo's median |i - j|: 113). Each body keeps its range of numbers, so
// per-body quantities (materials, Body::first_vertex) read the same in both
// orders. The stepper's callers see only the model's order: positions go in
// and out through to_network and to_model.
#include <vector>

#include "sim/model.hpp"

namespace impulse {

class VertexOrder {
 public:
  /// Every body's vertices in reverse Cuthill-McKee order of its edges.
  static VertexOrder bandwidth_reducing(const Model& model);
  /// The order from network_of_model, a permutation of 0 .. n - 1: network
  /// vertex network_of_model[v] is model vertex v.
  explicit VertexOrder(std::vector<int> network_of_model);
  VertexOrder() = default;

  int size() const { return int(network_of_model_.size()); }
  int network_of(int model_vertex) const { return network_of_model_[size_t(model_vertex)]; }
  int model_of(int network_vertex) const { return model_of_network_[size_t(network_vertex)]; }

  /// Row network_of(v) of *out = row v of x, for per-vertex rows of any width.
  template <class Matrix>
  void to_network(const Matrix& x, Matrix* out) const {
    out->resize(x.rows(), x.cols());
    for (int n = 0; n < size(); ++n) out->row(n) = x.row(model_of(n));
  }
  /// Row v of *out = row network_of(v) of x.
  template <class Matrix>
  void to_model(const Matrix& x, Matrix* out) const {
    out->resize(x.rows(), x.cols());
    for (int v = 0; v < size(); ++v) out->row(v) = x.row(network_of(v));
  }
  /// Entry network_of(v) of the result = entry v of per_vertex.
  template <class T>
  std::vector<T> to_network(const std::vector<T>& per_vertex) const {
    std::vector<T> out(per_vertex.size());
    for (int n = 0; n < size(); ++n) out[size_t(n)] = per_vertex[size_t(model_of(n))];
    return out;
  }
  /// The bodies with their tets and triangles in network vertex numbers.
  std::vector<Body> to_network(const std::vector<Body>& bodies) const;

 private:
  std::vector<int> network_of_model_, model_of_network_;
};

}  // namespace impulse
