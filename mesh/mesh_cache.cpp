#include "mesh/mesh_cache.hpp"

#include <unistd.h>

#include <atomic>
#include <cinttypes>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <system_error>

#include "io/install_layout.hpp"
#include "mesh/mesh_generation.hpp"
#include "sim/warnings.hpp"

#ifndef IMPULSE_GMSH_LIBRARY
#define IMPULSE_GMSH_LIBRARY ""
#endif

namespace impulse {
namespace {

constexpr const char* kMagic = "impulse mesh cache 1\n";

/// 64-bit FNV-1a (Fowler, Noll, Vo): a cache file name and a checksum, not a
/// cryptographic hash.
std::uint64_t fnv1a(const void* data, std::size_t n, std::uint64_t h = 14695981039346656037ull) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 1099511628211ull;
  return h;
}

/// "path size mtime" of a file, or "path missing".
std::string file_identity(const std::filesystem::path& path) {
  std::error_code ec;
  const std::filesystem::path real = std::filesystem::canonical(path, ec);
  if (ec) return path.string() + " missing";
  const auto size = std::filesystem::file_size(real, ec);
  const auto time = std::filesystem::last_write_time(real, ec).time_since_epoch().count();
  return real.string() + " " + std::to_string(size) + " " + std::to_string(time);
}

const std::string& mesher_identity() {
  static const std::string identity = "module " + file_identity(mesher_module_file()) + "; gmsh " +
                                      file_identity(IMPULSE_GMSH_LIBRARY);
  return identity;
}

// A field added to PrimitiveSpec or HoleSpec must join request_key below, or
// the cache would hand back meshes made without it; these sizes trip first.
static_assert(sizeof(HoleSpec) == 56 && sizeof(PrimitiveSpec) == 152,
              "PrimitiveSpec changed: add the new field to request_key (mesh/mesh_cache.cpp)");

/// Every field of the request, doubles as their bits (%a).
std::string request_key(const char* what, const PrimitiveSpec& s) {
  char buffer[512];
  std::snprintf(buffer, sizeof buffer,
                "%s %s size %a %a %a radius %a torus %a %a holes %s %d %a %a resolution %a vertices %d", what,
                s.kind.c_str(), s.size.x(), s.size.y(), s.size.z(), s.radius, s.major_radius, s.minor_radius,
                s.holes.shape.c_str(), s.holes.count, s.holes.radius, s.holes.inner_ratio, s.resolution,
                s.vertex_count);
  return std::string(buffer) + "; " + mesher_identity();
}

TetList& elements(TetMesh& m) { return m.tets; }
TriList& elements(TriMesh& m) { return m.triangles; }

template <typename T>
void append(std::string* out, const T* data, std::size_t count) {
  out->append(reinterpret_cast<const char*>(data), count * sizeof(T));
}

/// The entry's bytes: magic, key line, counts, vertices, elements, checksum.
template <typename Mesh>
std::string encode(const std::string& key, Mesh& mesh) {
  std::string data;
  const std::uint64_t counts[2] = {std::uint64_t(mesh.vertices.rows()), std::uint64_t(elements(mesh).rows())};
  append(&data, counts, 2);
  append(&data, mesh.vertices.data(), std::size_t(mesh.vertices.size()));
  append(&data, elements(mesh).data(), std::size_t(elements(mesh).size()));
  const std::uint64_t sum = fnv1a(data.data(), data.size());
  append(&data, &sum, 1);
  return kMagic + key + "\n" + data;
}

/// The mesh of an entry whose key is `key`; false for any other or broken one.
template <typename Mesh>
bool decode(const std::string& bytes, const std::string& key, Mesh* mesh) {
  const std::string head = kMagic + key + "\n";
  if (bytes.compare(0, head.size(), head) != 0) return false;
  const char* p = bytes.data() + head.size();
  const std::size_t left = bytes.size() - head.size();
  std::uint64_t counts[2];
  if (left < sizeof counts + sizeof(std::uint64_t)) return false;
  std::memcpy(counts, p, sizeof counts);
  auto& e = elements(*mesh);
  const int columns = int(std::remove_reference_t<decltype(e)>::ColsAtCompileTime);
  if (counts[0] > left / 24 || counts[1] > left / (sizeof(int) * columns)) return false;
  const std::size_t vertex_bytes = counts[0] * 3 * sizeof(double), element_bytes = counts[1] * columns * sizeof(int);
  if (left != sizeof counts + vertex_bytes + element_bytes + sizeof(std::uint64_t)) return false;
  std::uint64_t sum;
  std::memcpy(&sum, p + left - sizeof sum, sizeof sum);
  if (sum != fnv1a(p, left - sizeof sum)) return false;
  mesh->vertices.resize(Eigen::Index(counts[0]), 3);
  e.resize(Eigen::Index(counts[1]), columns);
  std::memcpy(mesh->vertices.data(), p + sizeof counts, vertex_bytes);
  std::memcpy(e.data(), p + sizeof counts + vertex_bytes, element_bytes);
  return true;
}

std::filesystem::path entry_path(const std::filesystem::path& dir, const std::string& key) {
  char name[32];
  std::snprintf(name, sizeof name, "%016" PRIx64 ".mesh", fnv1a(key.data(), key.size()));
  return dir / name;
}

void warn_once(const std::string& message) {
  static std::atomic<bool> warned{false};
  if (!warned.exchange(true)) report_warning("mesh cache", message + "; meshes are made anew each run");
}

/// Writes the entry through a temporary file renamed into place.
void store(const std::filesystem::path& file, const std::string& bytes) {
  std::error_code ec;
  std::filesystem::create_directories(file.parent_path(), ec);
  if (ec) return warn_once(file.parent_path().string() + ": cannot create the directory (" + ec.message() + ")");
  static std::atomic<unsigned> serial{0};
  const std::filesystem::path tmp =
      file.string() + ".tmp." + std::to_string(::getpid()) + "." + std::to_string(serial++);
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), std::streamsize(bytes.size()));
    out.close();
    if (!out) {
      std::filesystem::remove(tmp, ec);
      return warn_once(file.parent_path().string() + ": cannot write an entry");
    }
  }
  std::filesystem::rename(tmp, file, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    warn_once(file.string() + ": cannot rename the entry into place");
  }
}

/// The mesh of the entry for key() in the cache, else make()'s, stored there.
template <typename Mesh, typename Key, typename Make>
Mesh cached(Key key_of, Make make) {
  const std::filesystem::path dir = mesh_cache_dir();
  if (dir.empty()) return make();
  const std::string key = key_of();
  const std::filesystem::path file = entry_path(dir, key);
  Mesh mesh;
  {
    std::ifstream in(file, std::ios::binary);
    if (in) {
      std::stringstream bytes;
      bytes << in.rdbuf();
      if (decode(bytes.str(), key, &mesh)) return mesh;
    }
  }
  mesh = make();
  store(file, encode(key, mesh));
  return mesh;
}

}  // namespace

std::filesystem::path mesh_cache_dir() {
  if (const char* dir = std::getenv("IMPULSE_MESH_CACHE"); dir != nullptr && *dir != '\0')
    return std::string(dir) == "off" ? std::filesystem::path{} : std::filesystem::path(dir);
  if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg != nullptr && *xdg != '\0')
    return std::filesystem::path(xdg) / "impulse" / "meshes";
  if (const char* home = std::getenv("HOME"); home != nullptr && *home != '\0')
    return std::filesystem::path(home) / ".cache" / "impulse" / "meshes";
  return {};
}

TetMesh cached_tet_primitive(const PrimitiveSpec& spec) {
  return cached<TetMesh>([&] { return request_key("tet", spec); }, [&] { return generate_tet_primitive(spec); });
}

TriMesh cached_surface_primitive(const PrimitiveSpec& spec) {
  return cached<TriMesh>([&] { return request_key("surface", spec); },
                         [&] { return generate_surface_primitive(spec); });
}

// The key: the file (path, size, modification time) and the reader that read
// it (the program and the Gmsh library, as for the mesher).
TetMesh cached_msh_tet_mesh(const std::filesystem::path& path) {
  auto key = [&] {
    return "msh " + file_identity(path) + "; reader " + file_identity(file_reader_program("msh")) + "; gmsh " +
           file_identity(IMPULSE_GMSH_LIBRARY);
  };
  return cached<TetMesh>(key, [&] { return read_msh_tet_mesh(path); });
}

}  // namespace impulse
