#include "sim/mesh_topology.hpp"

#include "sim/grouped_lists.hpp"

#include <algorithm>
#include <queue>
#include <stdexcept>
#include <string>

namespace impulse {
namespace {

std::string edge_name(const std::pair<int, int>& e) {
  return "edge (" + std::to_string(e.first) + ", " + std::to_string(e.second) + ")";
}

void require_manifold(const EdgeTriangles& edges) {
  for (const auto& [edge, uses] : edges)
    if (uses.size() > 2)
      throw std::invalid_argument("non-manifold " + edge_name(edge) + " shared by " +
                                  std::to_string(uses.size()) + " triangles");
}

const std::vector<EdgeUse>& uses_of(const EdgeTriangles& edges, int a, int b) {
  return edges.at({std::min(a, b), std::max(a, b)});
}

/// Flips triangle t (swaps its second and third vertex).
void flip(TriList* F, int t) { std::swap((*F)(t, 1), (*F)(t, 2)); }

/// The triangles of the component of `seed`, each neighbour flipped to use the
/// shared edge opposite to the triangle it was reached from; marks them in
/// `component` and says whether every edge of the component has two triangles.
std::vector<int> orient_component(const EdgeTriangles& edges, int seed, int label, TriList* F,
                                  std::vector<int>* component, bool* closed) {
  std::vector<int> members;
  std::queue<int> q;
  q.push(seed);
  (*component)[seed] = label;
  *closed = true;
  while (!q.empty()) {
    const int t = q.front();
    q.pop();
    members.push_back(t);
    for (int k = 0; k < 3; ++k) {
      const int a = (*F)(t, k), b = (*F)(t, (k + 1) % 3);
      const auto& uses = uses_of(edges, a, b);
      if (uses.size() < 2) *closed = false;
      for (const EdgeUse& u : uses) {
        if (u.triangle == t || (*component)[u.triangle] >= 0) continue;
        for (int j = 0; j < 3; ++j)  // the neighbour must list (b, a), not (a, b)
          if ((*F)(u.triangle, j) == a && (*F)(u.triangle, (j + 1) % 3) == b) flip(F, u.triangle);
        (*component)[u.triangle] = label;
        q.push(u.triangle);
      }
    }
  }
  return members;
}

}  // namespace

EdgeTriangles edge_triangles(const TriList& triangles) {
  EdgeTriangles edges;
  for (int t = 0; t < triangles.rows(); ++t)
    for (int k = 0; k < 3; ++k) {
      const int a = triangles(t, k), b = triangles(t, (k + 1) % 3), c = triangles(t, (k + 2) % 3);
      edges[{std::min(a, b), std::max(a, b)}].push_back({t, c, a < b});
    }
  return edges;
}

std::vector<Hinge> find_hinges(const TriList& triangles) {
  const EdgeTriangles edges = edge_triangles(triangles);
  require_manifold(edges);
  std::vector<Hinge> hinges;
  for (const auto& [edge, uses] : edges) {
    if (uses.size() < 2) continue;
    if (uses[0].forward == uses[1].forward)
      throw std::invalid_argument("inconsistently oriented triangles at " + edge_name(edge));
    const EdgeUse& A = uses[0].forward ? uses[0] : uses[1];
    const EdgeUse& B = uses[0].forward ? uses[1] : uses[0];
    hinges.push_back({{edge.first, edge.second, A.opposite, B.opposite}});
  }
  return hinges;
}

bool is_closed_manifold(const TriList& triangles) {
  const EdgeTriangles edges = edge_triangles(triangles);
  for (const auto& [e, uses] : edges)
    if (uses.size() != 2) return false;
  return !edges.empty();
}

void orient_consistently(const Positions& vertices, TriList* triangles) {
  const EdgeTriangles edges = edge_triangles(*triangles);
  require_manifold(edges);
  TriList& F = *triangles;
  std::vector<int> component(F.rows(), -1);
  int components = 0;
  for (int seed = 0; seed < F.rows(); ++seed) {
    if (component[seed] >= 0) continue;
    bool closed = false;
    const std::vector<int> members = orient_component(edges, seed, components++, &F, &component, &closed);
    if (!closed) continue;
    double volume6 = 0.0;  // sum of x0 . (x1 x x2): six times the enclosed volume
    for (int t : members)
      volume6 += vertices.row(F(t, 0)).dot(vertices.row(F(t, 1)).cross(vertices.row(F(t, 2))));
    if (volume6 < 0)
      for (int t : members) flip(&F, t);
  }
}

TriList tet_boundary_faces(const TetList& tets) {
  // Faces of a positively oriented tet (a, b, c, d), each oriented outward.
  static const int kFaces[4][3] = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  std::map<std::array<int, 3>, std::pair<int, std::array<int, 3>>> faces;  // sorted -> (count, oriented)
  for (int t = 0; t < tets.rows(); ++t)
    for (const auto& f : kFaces) {
      const std::array<int, 3> oriented{tets(t, f[0]), tets(t, f[1]), tets(t, f[2])};
      std::array<int, 3> key = oriented;
      std::sort(key.begin(), key.end());
      auto& entry = faces[key];
      entry.first++;
      entry.second = oriented;
    }
  std::vector<std::array<int, 3>> boundary;
  for (const auto& [key, entry] : faces)
    if (entry.first == 1) boundary.push_back(entry.second);
  TriList out(boundary.size(), 3);
  for (size_t i = 0; i < boundary.size(); ++i) out.row(i) << boundary[i][0], boundary[i][1], boundary[i][2];
  return out;
}

EdgeIndex::EdgeIndex(const std::vector<Body>& bodies) {
  // Every element edge as (min, max), then grouped by min (a counting sort).
  std::vector<std::array<int, 2>> pairs;
  auto add = [&](int a, int b) { pairs.push_back({std::min(a, b), std::max(a, b)}); };
  for (const Body& b : bodies) {
    for (int t = 0; t < b.tets.rows(); ++t)
      for (int i = 0; i < 4; ++i)
        for (int j = i + 1; j < 4; ++j) add(b.tets(t, i), b.tets(t, j));
    for (int t = 0; t < b.triangles.rows(); ++t)
      for (int i = 0; i < 3; ++i) add(b.triangles(t, i), b.triangles(t, (i + 1) % 3));
  }
  int vertices = 0;
  for (const auto& p : pairs) vertices = std::max(vertices, p[1] + 1);
  GroupedLists<int> partners = group_by_key<int>(
      vertices, int(pairs.size()), [&](int i) { return pairs[size_t(i)][0]; }, [&](int i) { return pairs[size_t(i)][1]; });
  // Each vertex's partners sorted and made unique.
  first_.assign(size_t(vertices) + 1, 0);
  for (int a = 0; a < vertices; ++a) {
    const auto begin = partners.items.begin() + partners.offset[size_t(a)];
    const auto end = partners.items.begin() + partners.offset[size_t(a) + 1];
    std::sort(begin, end);
    for (auto it = begin; it != end; ++it)
      if (it == begin || *it != *(it - 1)) edges_.push_back({a, *it});
    first_[size_t(a) + 1] = int(edges_.size());
  }
}

int EdgeIndex::id(int a, int b) const {
  if (a > b) std::swap(a, b);
  if (a >= 0 && size_t(a) + 1 < first_.size()) {
    const auto begin = edges_.begin() + first_[size_t(a)], end = edges_.begin() + first_[size_t(a) + 1];
    const auto it = std::lower_bound(begin, end, std::array<int, 2>{a, b});
    if (it != end && (*it)[1] == b) return int(it - edges_.begin());
  }
  throw std::out_of_range("EdgeIndex: (" + std::to_string(a) + ", " + std::to_string(b) + ") is no edge");
}

}  // namespace impulse
