#include "io/shipped_checksums.hpp"

// SHA-256 from Nettle (nettle-dev): OpenSSL's libcrypto did the same, but
// linking it cost every process about 2.5 ms and 120 page faults at start on
// the development host (docs/performance.md, "HDF5 linked statically, and
// malloc's blocks on its heaps").
#include <nettle/sha2.h>

#include <cstdint>
#include <cstdio>
#include <fstream>
#include <vector>

namespace impulse {

std::string sha256_of_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return "";
  sha256_ctx context;
  sha256_init(&context);
  std::vector<char> buffer(1 << 16);
  while (in) {
    in.read(buffer.data(), std::streamsize(buffer.size()));
    if (in.gcount() > 0)
      sha256_update(&context, size_t(in.gcount()), reinterpret_cast<const std::uint8_t*>(buffer.data()));
  }
  if (in.bad()) return "";
  std::uint8_t digest[SHA256_DIGEST_SIZE];
  sha256_digest(&context, SHA256_DIGEST_SIZE, digest);
  std::string hex;
  char byte[3];
  for (std::uint8_t value : digest) {
    std::snprintf(byte, sizeof byte, "%02x", value);
    hex += byte;
  }
  return hex;
}

bool matches_shipped_checksum(const std::filesystem::path& path) {
  std::ifstream sums(path.parent_path() / "SHA256SUMS");
  if (!sums) return false;
  const std::string name = path.filename().string();
  for (std::string line; std::getline(sums, line);) {
    // "<64 hex>  <name>" (text mode) or "<64 hex> *<name>" (binary mode).
    if (line.size() < 67 || line[64] != ' ' || (line[65] != ' ' && line[65] != '*')) continue;
    if (line.compare(66, std::string::npos, name) != 0) continue;
    return line.compare(0, 64, sha256_of_file(path)) == 0;
  }
  return false;
}

}  // namespace impulse
