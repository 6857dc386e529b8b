#pragma once
// Running a third-party reader that may crash on malformed input in a child
// process, so that its crash becomes a clean error instead of killing impulse.
// Found by fuzzing (docs/robustness.md): Gmsh 4.8 dereferences a null pointer
// in GModel::_readMSH2 on an MSH 2.2 file with duplicate element tags, and
// HDF5 1.10.8 reads freed memory decoding a corrupt attribute message.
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

/// Returns read(), after a first run of it in a child process: if that crashes
/// (Debian's HDF5 1.10 is not memory-safe on corrupt files: fuzzing found a
/// use-after-free and a segfault in its attribute decoding), throws
/// Error("NAME: the HDF5 library crashed (...) reading the file; it is corrupt")
/// instead. A clean error in the child is left for read() to throw here, with
/// its own type. Costs one extra read of the file.
template <typename Error, typename Read>
auto read_guarded(const std::string& name, Read read) {
  try {
    run_isolated([&] {
      read();
      return std::string();
    });
  } catch (const IsolatedCallCrashed& e) {
    throw Error(name + ": the HDF5 library " + e.what() + " reading the file; it is corrupt");
  } catch (const std::exception&) {
  }
  return read();
}

}  // namespace impulse
