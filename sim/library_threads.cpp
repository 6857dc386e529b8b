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

// Whether the calling thread is inside a ScopedSerialOpenMp that took effect,
// and how many regions it ran directly there.
thread_local int serial_scope_depth = 0;
thread_local long regions_run_directly = 0;

using GompParallel = void (*)(void (*)(void*), void*, unsigned, unsigned);

/// libgomp's own GOMP_parallel, the next definition after impulse's (nullptr
/// when no OpenMP runtime is loaded).
GompParallel libgomp_parallel() {
  static const GompParallel next = [] {
    void* found = ::dlvsym(RTLD_NEXT, "GOMP_parallel", "GOMP_4.0");
    if (found == nullptr) found = ::dlsym(RTLD_NEXT, "GOMP_parallel");
    return reinterpret_cast<GompParallel>(found);
  }();
  return next;
}

}  // namespace

bool use_single_threaded_blas() {
  if (std::getenv("OPENBLAS_NUM_THREADS") != nullptr) return true;
  auto set = loaded_function<void (*)(int)>("openblas_set_num_threads");
  if (set == nullptr) return false;
  // Setting the count again would start a stopped pool (stop_idle_blas_threads):
  // OpenBLAS 0.3.21 restarts it there, as after a fork.
  auto get = loaded_function<int (*)()>("openblas_get_num_threads");
  if (get == nullptr || get() != 1) set(1);
  return true;
}

bool stop_idle_blas_threads() {
  if (std::getenv("OPENBLAS_NUM_THREADS") != nullptr) return false;  // no pool, or the user's
  auto threads = loaded_function<int (*)()>("openblas_get_num_threads");
  auto shutdown = loaded_function<int (*)()>("blas_thread_shutdown_");
  if (threads == nullptr || shutdown == nullptr || threads() != 1) return false;
  return shutdown() == 0;
}

ScopedSerialOpenMp::ScopedSerialOpenMp() {
  static const bool user_decides = user_sets_openmp_threads();
  const OpenMpLevels& omp = openmp_levels();
  if (user_decides || omp.get == nullptr || omp.set == nullptr) return;
  saved_levels_ = omp.get();
  omp.set(0);
  ++serial_scope_depth;
}

ScopedSerialOpenMp::~ScopedSerialOpenMp() {
  if (saved_levels_ < 0) return;
  --serial_scope_depth;
  openmp_levels().set(saved_levels_);
}

long openmp_regions_run_directly() { return regions_run_directly; }

}  // namespace impulse

/// The entry point of every `#pragma omp parallel` GCC compiles (libgomp's ABI
/// since GCC 4.9, symbol version GOMP_4.0): run `fn(data)` on a team of
/// `num_threads`. Inside a ScopedSerialOpenMp the calling thread runs the body
/// itself, as a one-thread team would, without the team's barrier and its
/// futex call (sim/library_threads.hpp); everywhere else libgomp does it.
extern "C" __attribute__((visibility("default"))) void GOMP_parallel(void (*fn)(void*), void* data,
                                                                     unsigned num_threads,
                                                                     unsigned flags) {
  using namespace impulse;
  const GompParallel libgomp = libgomp_parallel();
  if (serial_scope_depth == 0 && libgomp != nullptr) return libgomp(fn, data, num_threads, flags);
  ++regions_run_directly;
  fn(data);
}
