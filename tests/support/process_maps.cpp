#include "tests/support/process_maps.hpp"

#include <fstream>

namespace impulse::testing {

bool mapped(const std::string& name) {
  std::ifstream maps("/proc/self/maps");
  std::string line;
  while (std::getline(maps, line))
    if (line.find(name) != std::string::npos) return true;
  return false;
}

}  // namespace impulse::testing
