#include "sim/library_threads.hpp"

#include <dlfcn.h>

#include <cstdlib>
#include <initializer_list>

namespace impulse {

namespace {

template <typename Function>
Function loaded_function(const char* name) {
  return reinterpret_cast<Function>(::dlsym(RTLD_DEFAULT, name));
}

bool user_sets_openmp_threads() {
  for (const char* name : {"OMP_MAX_ACTIVE_LEVELS", "OMP_THREAD_LIMIT", "OMP_NUM_THREADS"})
    if (std::getenv(name) != nullptr) return true;
  return false;
}

using GetLevels = int (*)();
using SetLevels = void (*)(int);

}  // namespace

bool use_single_threaded_blas() {
  if (std::getenv("OPENBLAS_NUM_THREADS") != nullptr) return true;
  auto set = loaded_function<void (*)(int)>("openblas_set_num_threads");
  if (set == nullptr) return false;
  set(1);
  return true;
}

ScopedSerialOpenMp::ScopedSerialOpenMp() {
  static const bool user_decides = user_sets_openmp_threads();
  static const auto get = loaded_function<GetLevels>("omp_get_max_active_levels");
  static const auto set = loaded_function<SetLevels>("omp_set_max_active_levels");
  if (user_decides || get == nullptr || set == nullptr) return;
  saved_levels_ = get();
  set(0);
}

ScopedSerialOpenMp::~ScopedSerialOpenMp() {
  if (saved_levels_ < 0) return;
  static const auto set = loaded_function<SetLevels>("omp_set_max_active_levels");
  set(saved_levels_);
}

}  // namespace impulse
