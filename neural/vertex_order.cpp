#include "neural/vertex_order.hpp"

#include <boost/graph/adjacency_list.hpp>
#include <boost/graph/cuthill_mckee_ordering.hpp>
#include <numeric>
#include <stdexcept>

#include "sim/mesh_topology.hpp"

namespace impulse {
namespace {

using BodyGraph =
    boost::adjacency_list<boost::vecS, boost::vecS, boost::undirectedS,
                          boost::property<boost::vertex_color_t, boost::default_color_type,
                                          boost::property<boost::vertex_degree_t, int>>>;

/// Reverse Cuthill-McKee order of one body: model vertex first + k for k in
/// the returned order, the body's edges given in global numbers. Every
/// connected component is numbered in turn, each from a pseudo-peripheral
/// vertex (Boost.Graph's overload without a start vertex).
std::vector<int> reverse_cuthill_mckee(const Body& body, const std::vector<std::array<int, 2>>& edges) {
  BodyGraph graph(size_t(body.vertex_count));
  for (const auto& [a, b] : edges) boost::add_edge(size_t(a - body.first_vertex), size_t(b - body.first_vertex), graph);
  std::vector<BodyGraph::vertex_descriptor> order(size_t(body.vertex_count));
  boost::cuthill_mckee_ordering(graph, order.rbegin(), boost::get(boost::vertex_color, graph),
                                boost::make_degree_map(graph));
  return std::vector<int>(order.begin(), order.end());
}

}  // namespace

VertexOrder::VertexOrder(std::vector<int> network_of_model)
    : network_of_model_(std::move(network_of_model)), model_of_network_(network_of_model_.size(), -1) {
  for (size_t v = 0; v < network_of_model_.size(); ++v) {
    const int n = network_of_model_[v];
    if (n < 0 || size_t(n) >= network_of_model_.size() || model_of_network_[size_t(n)] != -1)
      throw std::invalid_argument("VertexOrder: network_of_model is not a permutation (vertex " +
                                  std::to_string(v) + " -> " + std::to_string(n) + ")");
    model_of_network_[size_t(n)] = int(v);
  }
}

VertexOrder VertexOrder::bandwidth_reducing(const Model& model) {
  std::vector<int> network_of_model(size_t(model.vertex_count()));
  std::iota(network_of_model.begin(), network_of_model.end(), 0);  // vertices of no body keep their numbers
  for (const Body& body : model.bodies()) {
    const std::vector<int> order = reverse_cuthill_mckee(body, EdgeIndex({body}).edges());
    for (size_t k = 0; k < order.size(); ++k)
      network_of_model[size_t(body.first_vertex + order[k])] = body.first_vertex + int(k);
  }
  return VertexOrder(std::move(network_of_model));
}

std::vector<Body> VertexOrder::to_network(const std::vector<Body>& bodies) const {
  std::vector<Body> out = bodies;
  for (Body& b : out) {
    for (Eigen::Index k = 0; k < b.tets.size(); ++k) b.tets.data()[k] = network_of(b.tets.data()[k]);
    for (Eigen::Index k = 0; k < b.triangles.size(); ++k) b.triangles.data()[k] = network_of(b.triangles.data()[k]);
  }
  return out;
}

}  // namespace impulse
