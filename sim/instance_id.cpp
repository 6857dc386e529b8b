#include "sim/instance_id.hpp"

#include <atomic>

namespace impulse {

std::uint64_t InstanceId::next() {
  static std::atomic<std::uint64_t> counter{0};
  return ++counter;
}

}  // namespace impulse
