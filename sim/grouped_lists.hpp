#pragma once
// Items grouped by an integer key, stored as compressed rows (CSR): the
// incidence lists of meshes and graphs (a vertex's edges, an edge's tets, a
// node's incoming edges), built by one stable counting sort, O(n + keys).
#include <cstddef>
#include <vector>

namespace impulse {

template <typename T>
struct GroupedLists {
  std::vector<int> offset{0};  ///< list k is items[offset[k] .. offset[k + 1]); size keys + 1
  std::vector<T> items;

  int lists() const { return int(offset.size()) - 1; }
  const T* begin(int k) const { return items.data() + offset[k]; }
  const T* end(int k) const { return items.data() + offset[k + 1]; }
};

/// For i = 0 .. n - 1, item(i) appended to list key(i) (0 <= key(i) < keys).
/// Stable: each list holds its items in increasing i, which is the order a
/// serial loop over i visits them in, so sums over a list in parallel over
/// keys equal the serial loop's bitwise.
template <typename T, typename Key, typename Item>
GroupedLists<T> group_by_key(int keys, int n, Key key, Item item) {
  GroupedLists<T> g;
  g.offset.assign(std::size_t(keys) + 1, 0);
  for (int i = 0; i < n; ++i) ++g.offset[std::size_t(key(i)) + 1];
  for (int k = 0; k < keys; ++k) g.offset[std::size_t(k) + 1] += g.offset[std::size_t(k)];
  g.items.resize(std::size_t(n));
  std::vector<int> next(g.offset.begin(), g.offset.end() - 1);
  for (int i = 0; i < n; ++i) g.items[std::size_t(next[std::size_t(key(i))]++)] = item(i);
  return g;
}

}  // namespace impulse
