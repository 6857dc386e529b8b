// The libraries under impulse stay on the threads impulse gives them
// (sim/library_threads.hpp): CHOLMOD's OpenMP teams run on the calling thread.
#include <dirent.h>
#include <dlfcn.h>

#include <cstdlib>

#include <gtest/gtest.h>

#include "sim/cholmod_solver.hpp"
#include "sim/library_threads.hpp"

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

TEST(LibraryThreads, ScopedSerialOpenMpSetsNoActiveLevelsAndRestores) {
  auto get = reinterpret_cast<Levels>(::dlsym(RTLD_DEFAULT, "omp_get_max_active_levels"));
  if (get == nullptr) GTEST_SKIP() << "no OpenMP runtime loaded (CHOLMOD built without OpenMP)";
  if (user_sets_openmp()) GTEST_SKIP() << "OMP_* set in the environment: the guard leaves it";
  const int before = get();
  ASSERT_GT(before, 0);
  {
    const ScopedSerialOpenMp serial;
    EXPECT_EQ(get(), 0);
  }
  EXPECT_EQ(get(), before);
}

TEST(LibraryThreads, CholmodFactorizationStartsNoThreads) {
  if (::dlsym(RTLD_DEFAULT, "omp_get_max_active_levels") == nullptr)
    GTEST_SKIP() << "no OpenMP runtime loaded (CHOLMOD built without OpenMP)";
  if (user_sets_openmp()) GTEST_SKIP() << "OMP_* set in the environment: the guard leaves it";
  std::vector<double> values;
  const UpperPattern pattern = grid_laplacian(24, &values);
  CholmodSolver solver;
  solver.analyze(pattern);
  const int threads_before = threads_of_this_process();
  ASSERT_GT(threads_before, 0);
  ASSERT_TRUE(solver.factorize(values));
  EXPECT_EQ(threads_of_this_process(), threads_before)
      << "CHOLMOD's factorization started threads of its own (an OpenMP team)";
  Eigen::VectorXd b = Eigen::VectorXd::Ones(pattern.n), x;
  solver.solve(b, &x);
  EXPECT_GT(x.norm(), 0.0);
  EXPECT_NEAR(7.0 * x[0] - x[1] - x[24] - x[24 * 24], 1.0, 1e-9);  // corner row of A x = b
}

}  // namespace
}  // namespace impulse
