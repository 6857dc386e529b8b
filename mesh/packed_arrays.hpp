#pragma once
// Arrays as bytes, for the mesh reader program's reply (mesh/tet_mesh_io.cpp):
// each array is its 64-bit element count followed by its raw values.
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "mesh/tet_mesh_io.hpp"

namespace impulse {

template <typename T>
void pack(const std::vector<T>& v, std::string* out) {
  const std::uint64_t n = v.size();
  out->append(reinterpret_cast<const char*>(&n), sizeof(n));
  if (n > 0) out->append(reinterpret_cast<const char*>(v.data()), n * sizeof(T));
}

/// Reads the next array at *at; throws MeshError on a reply too short for it.
template <typename T>
void unpack(const std::string& in, size_t* at, std::vector<T>* v) {
  std::uint64_t n = 0;
  if (*at + sizeof(n) > in.size()) throw MeshError("internal: short reply from the mesh reader");
  std::memcpy(&n, in.data() + *at, sizeof(n));
  *at += sizeof(n);
  if (n > (in.size() - *at) / sizeof(T)) throw MeshError("internal: short reply from the mesh reader");
  v->resize(n);
  if (n > 0) std::memcpy(v->data(), in.data() + *at, n * sizeof(T));
  *at += n * sizeof(T);
}

}  // namespace impulse
