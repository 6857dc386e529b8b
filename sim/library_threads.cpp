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

/// OpenMP's max-active-levels accessors, found once in the loaded runtime
/// (nullptr where none is loaded).
struct OpenMpLevels {
  using Get = int (*)();
  using Set = void (*)(int);
  Get get = loaded_function<Get>("omp_get_max_active_levels");
  Set set = loaded_function<Set>("omp_set_max_active_levels");
};

const OpenMpLevels& openmp_levels() {
  static const OpenMpLevels levels;
  return levels;
}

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
  const OpenMpLevels& omp = openmp_levels();
  if (user_decides || omp.get == nullptr || omp.set == nullptr) return;
  saved_levels_ = omp.get();
  omp.set(0);
}

ScopedSerialOpenMp::~ScopedSerialOpenMp() {
  if (saved_levels_ >= 0) openmp_levels().set(saved_levels_);
}

}  // namespace impulse
