#pragma once
// Running a third-party reader that may crash on malformed input in a child
// process, so that its crash becomes a clean error instead of killing impulse.
// Found by fuzzing (docs/robustness.md): Gmsh 4.8 dereferences a null pointer
// in GModel::_readMSH2 on an MSH 2.2 file with duplicate element tags.
#include <functional>
#include <stdexcept>
#include <string>

namespace impulse {

/// The child died (a signal, or an exit without a result); `what()` says how.
class IsolatedCallCrashed : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Runs `work` in a forked child and returns the bytes it produced. An
/// exception thrown by `work` is rethrown here as std::runtime_error with its
/// message; a crash of the child throws IsolatedCallCrashed. The child shares
/// nothing with the parent after the fork: `work` must only compute.
std::string run_isolated(const std::function<std::string()>& work);

}  // namespace impulse
