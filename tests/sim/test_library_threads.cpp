// The libraries under impulse stay on the threads impulse gives them
// (sim/library_threads.hpp): CHOLMOD's OpenMP teams run on the calling thread.
#include <dirent.h>
#include <dlfcn.h>

#include <atomic>
#include <cstdlib>
#include <thread>

#include <gtest/gtest.h>

#include "sim/cholmod_solver.hpp"
#include "sim/library_threads.hpp"

// libgomp's entry point for a parallel region, defined by impulse
// (sim/library_threads.cpp) in front of libgomp's own.
extern "C" void GOMP_parallel(void (*fn)(void*), void* data, unsigned num_threads, unsigned flags);

namespace impulse {
namespace {

int threads_of_this_process() {
  DIR* tasks = ::opendir("/proc/self/task");
  if (tasks == nullptr) return -1;
  int count = 0;
  while (const dirent* entry = ::readdir(tasks))
    if (entry->d_name[0] != '.') ++count;
  ::closedir(tasks);
  return count;
}

bool user_sets_openmp() {
  return std::getenv("OMP_MAX_ACTIVE_LEVELS") || std::getenv("OMP_THREAD_LIMIT") ||
         std::getenv("OMP_NUM_THREADS");
}

// Upper triangle of the 7-point Laplacian plus identity on a k^3 grid: SPD, and
// its nested-dissection factor has supernodes far above the 64 rows at which
// CHOLMOD opens an OpenMP team.
UpperPattern grid_laplacian(int k, std::vector<double>* values) {
  UpperPattern p;
  p.n = k * k * k;
  p.col_ptr.push_back(0);
  auto index = [k](int x, int y, int z) { return (z * k + y) * k + x; };
  for (int z = 0; z < k; ++z)
    for (int y = 0; y < k; ++y)
      for (int x = 0; x < k; ++x) {  // column index(x, y, z): rows above the diagonal, sorted
        if (z > 0) p.row_idx.push_back(index(x, y, z - 1)), values->push_back(-1.0);
        if (y > 0) p.row_idx.push_back(index(x, y - 1, z)), values->push_back(-1.0);
        if (x > 0) p.row_idx.push_back(index(x - 1, y, z)), values->push_back(-1.0);
        p.row_idx.push_back(index(x, y, z)), values->push_back(7.0);
        p.col_ptr.push_back(static_cast<int>(p.row_idx.size()));
      }
  return p;
}

using Levels = int (*)();

/// Tests of ScopedSerialOpenMp's effect: skipped where it is a no-op (no
/// OpenMP runtime, or OMP_* set by the user).
class SerialOpenMp : public ::testing::Test {
 protected:
  void SetUp() override {
    if (::dlsym(RTLD_DEFAULT, "omp_get_max_active_levels") == nullptr)
      GTEST_SKIP() << "no OpenMP runtime loaded (CHOLMOD built without OpenMP)";
    if (user_sets_openmp()) GTEST_SKIP() << "OMP_* set in the environment: the guard leaves it";
  }
  /// A solver analyzed for grid_laplacian(24), whose values land in values_.
  void analyze(CholmodSolver* solver) {
    pattern_ = grid_laplacian(24, &values_);
    solver->analyze(pattern_);
  }
  UpperPattern pattern_;
  std::vector<double> values_;
};

TEST_F(SerialOpenMp, SetsNoActiveLevelsAndRestores) {
  auto get = reinterpret_cast<Levels>(::dlsym(RTLD_DEFAULT, "omp_get_max_active_levels"));
  const int before = get();
  ASSERT_GT(before, 0);
  {
    const ScopedSerialOpenMp serial;
    EXPECT_EQ(get(), 0);
  }
  EXPECT_EQ(get(), before);
}

TEST_F(SerialOpenMp, CholmodFactorizationStartsNoThreads) {
  CholmodSolver solver;
  analyze(&solver);
  const int threads_before = threads_of_this_process();
  ASSERT_GT(threads_before, 0);
  ASSERT_TRUE(solver.factorize(values_));
  EXPECT_EQ(threads_of_this_process(), threads_before)
      << "CHOLMOD's factorization started threads of its own (an OpenMP team)";
  Eigen::VectorXd b = Eigen::VectorXd::Ones(pattern_.n), x;
  solver.solve(b, &x);
  EXPECT_GT(x.norm(), 0.0);
  EXPECT_NEAR(7.0 * x[0] - x[1] - x[24] - x[24 * 24], 1.0, 1e-9);  // corner row of A x = b
}

TEST(LibraryThreads, StoppingOpenBlasIdlePoolEndsItsThreadsAndBlasStillWorks) {
  if (::dlsym(RTLD_DEFAULT, "blas_thread_shutdown_") == nullptr)
    GTEST_SKIP() << "the loaded BLAS is not OpenBLAS with a thread pool";
  if (std::getenv("OPENBLAS_NUM_THREADS") != nullptr)
    GTEST_SKIP() << "OPENBLAS_NUM_THREADS set: OpenBLAS started no pool, or the user decides";
  if (std::thread::hardware_concurrency() < 2) GTEST_SKIP() << "one core: OpenBLAS starts no pool";
  ASSERT_TRUE(use_single_threaded_blas());
  const int before = threads_of_this_process();
  const bool stopped = stop_idle_blas_threads();
  const int after = threads_of_this_process();
  ASSERT_TRUE(stopped);
  EXPECT_LT(after, before) << "OpenBLAS's pool threads are still there";

  // A solver (which asks for one BLAS thread again) and a factorization with
  // BLAS (dgemm, dsyrk) must not start the pool again.
  std::vector<double> values;
  const UpperPattern pattern = grid_laplacian(16, &values);
  CholmodSolver solver;
  solver.analyze(pattern);
  ASSERT_TRUE(solver.factorize(values));
  EXPECT_EQ(threads_of_this_process(), after) << "OpenBLAS's pool started again";
  Eigen::VectorXd b = Eigen::VectorXd::Ones(pattern.n), x;
  solver.solve(b, &x);
  EXPECT_NEAR(7.0 * x[0] - x[1] - x[16] - x[16 * 16], 1.0, 1e-9);  // corner row of A x = b
}

TEST_F(SerialOpenMp, CholmodRegionsRunWithoutLibgompTeams) {
  CholmodSolver solver;
  analyze(&solver);
  const long before = openmp_regions_run_directly();
  ASSERT_TRUE(solver.factorize(values_));
  EXPECT_GT(openmp_regions_run_directly() - before, 100)
      << "CHOLMOD's regions went to libgomp's GOMP_parallel, each ending at a futex call";
}

// What a region body records: the team size it ran in (omp_get_num_threads).
struct RegionProbe {
  int (*team_size)() = reinterpret_cast<int (*)()>(::dlsym(RTLD_DEFAULT, "omp_get_num_threads"));
  std::atomic<int> largest_team{0};
  std::atomic<int> bodies{0};
};

void record_team(void* probe_pointer) {
  auto* probe = static_cast<RegionProbe*>(probe_pointer);
  int team = probe->team_size();
  int seen = probe->largest_team.load();
  while (team > seen && !probe->largest_team.compare_exchange_weak(seen, team)) {
  }
  ++probe->bodies;
}

TEST_F(SerialOpenMp, RegionsOutsideTheScopeGetLibgompTeams) {
  RegionProbe outside;
  const long before = openmp_regions_run_directly();
  GOMP_parallel(record_team, &outside, 2, 0);
  EXPECT_EQ(outside.largest_team.load(), 2) << "a team of 2 asked for outside the scope";
  EXPECT_EQ(outside.bodies.load(), 2);
  EXPECT_EQ(openmp_regions_run_directly(), before);

  RegionProbe inside;
  {
    const ScopedSerialOpenMp serial;
    GOMP_parallel(record_team, &inside, 2, 0);
  }
  EXPECT_EQ(inside.largest_team.load(), 1) << "inside the scope the caller runs the body alone";
  EXPECT_EQ(inside.bodies.load(), 1);
  EXPECT_EQ(openmp_regions_run_directly(), before + 1);
}

}  // namespace
}  // namespace impulse
