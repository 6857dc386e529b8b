#include "mesh/memory_guard.hpp"

#include <fstream>
#include <sstream>

#include <unistd.h>

#include "mesh/tet_mesh_io.hpp"

namespace impulse {

double available_memory_bytes() {
  std::ifstream in("/proc/meminfo");
  std::string key;
  double kib = 0.0;
  std::string unit;
  while (in >> key >> kib >> unit)
    if (key == "MemAvailable:") return kib * 1024.0;
  return double(sysconf(_SC_PHYS_PAGES)) * double(sysconf(_SC_PAGESIZE));
}

void require_mesh_memory(double vertices, const std::string& what) {
  const double need = vertices * kBytesPerMeshVertex, have = available_memory_bytes();
  if (!(need <= have)) {
    std::ostringstream os;
    os.precision(3);
    os << what << " would need about " << need / (1u << 30) << " GiB (about " << vertices
       << " vertices at " << kBytesPerMeshVertex / 1024 << " KiB each), more than the " << have / (1u << 30)
       << " GiB of memory available; use a coarser resolution or fewer vertices";
    throw MeshError(os.str());
  }
}

}  // namespace impulse
