#pragma once
// A process-unique number per object, for caches that must know whether they
// still describe the object they were built for. An address does not tell: a
// Model allocated where a freed one was has the same address and other
// contents. The number is new on every construction, copy and assignment, and
// never 0 (which a cache can use for "bound to nothing").
#include <cstdint>

namespace impulse {

class InstanceId {
 public:
  InstanceId() : value_(next()) {}
  InstanceId(const InstanceId&) : value_(next()) {}
  InstanceId& operator=(const InstanceId&) {
    value_ = next();
    return *this;
  }
  std::uint64_t value() const { return value_; }

 private:
  static std::uint64_t next();
  std::uint64_t value_;
};

}  // namespace impulse
