#pragma once
// How many threads the libraries under impulse may start: TBB owns the cores.
//
// BLAS. OpenBLAS (libopenblas0-pthread, the Debian BLAS impulse installs) starts
// one pthread per core, and its threads spin while they wait. Beside TBB's workers
// (element assembly) or another process they take the cores' time from the work:
// measured on this 2-core machine (issue 24, docs/performance.md), one OpenBLAS
// thread made `ie` on the Armadillo 1.1x faster with the machine idle and 1.5x
// with one other busy process, and a cloth_torus factorization 84 -> 40 ms beside a
// training job; it was never slower. impulse therefore runs BLAS on one thread.
//
// OpenMP. Debian's CHOLMOD 3 is built with OpenMP: its supernodal factorization
// opens a team of CHOLMOD_OMP_NUM_THREADS (4, fixed at its build, whatever the
// core count) for the assembly loops of every large supernode, tens of thousands
// of teams per Armadillo factorization. On 2 cores the team's threads sleep and
// wake on futexes between them: 353k futex calls in one Armadillo `ie` step
// (`strace -c -f`), 181k with the teams serial (docs/performance.md, "Threads").
// The factorization's real work is in the BLAS calls, so impulse runs those
// regions on the calling thread (ScopedSerialOpenMp).
//
// A region that runs on one thread still costs libgomp a system call: GCC turns
// `#pragma omp parallel` into GOMP_parallel(fn, data, n, flags), and libgomp
// ends even a one-thread team at a barrier whose last arrival wakes the futex of
// everyone waiting, unconditionally (libgomp/config/linux/bar.c,
// gomp_team_barrier_wait_end). CHOLMOD opens two such regions per descendant
// supernode: 543k futex calls in a 3-step Armadillo `ie` run, about 0.4 s of
// system time on this machine's paravirtualized guest. So inside the scope
// impulse's own GOMP_parallel (below, found before libgomp's because the
// program defines it) calls the region's body directly on the calling thread.
// That is what a one-thread team computes: CHOLMOD 3's regions are
// statically scheduled loops (its only OpenMP imports are GOMP_parallel,
// omp_get_num_threads and omp_get_thread_num, `nm -D libcholmod.so.3`), and
// outside a team those report 1 thread and thread 0. Outside the scope every
// call goes on to libgomp's GOMP_parallel unchanged. Measured in
// docs/performance.md ("CHOLMOD's one-thread teams without libgomp"). In a
// Python process CHOLMOD binds to this definition (in the _impulse extension)
// only if the extension loads before libgomp is in the global scope, which
// `import torch` does; otherwise its regions go through libgomp as before
// (docs/python.md says what that costs and how to import).
namespace impulse {

/// Limits the loaded BLAS to one thread when it is OpenBLAS (found by name at run
/// time, so impulse does not link OpenBLAS itself). Returns false when the BLAS has
/// no such setting (the reference BLAS is single-threaded anyway). An explicit
/// OPENBLAS_NUM_THREADS in the environment is left as the user set it.
bool use_single_threaded_blas();

/// Ends OpenBLAS's thread pool after use_single_threaded_blas(), for a program
/// at its start, while it runs one thread. OpenBLAS starts its pool (one
/// pthread per further core) when it loads, before main(), and a pool thread
/// with no work yields the core in a loop (sched_yield) for OpenBLAS's thread
/// timeout, about 2^28 cycles, before it sleeps: 3,073 of the 4,717
/// sched_yield calls of a 20-step cloth_torus `ie` run (`strace -c -f`,
/// against 1,644 with OPENBLAS_NUM_THREADS=1 in the environment, which keeps
/// OpenBLAS from starting the pool at all). With one BLAS thread the pool does
/// no work, so `blas_thread_shutdown_` (OpenBLAS's own, the one its fork
/// handler calls) joins it; OpenBLAS starts it again if a caller later asks
/// for more threads. Returns whether a pool was ended. Not for libraries (the
/// Python bindings): another thread of the process may be inside BLAS there.
bool stop_idle_blas_threads();

/// While alive, every OpenMP parallel region the calling thread opens runs on that
/// thread alone (OpenMP 5.0, sec. 2.6.1: with max-active-levels-var 0 no region is
/// active, so each gets one thread), and without libgomp's team and barrier
/// (above). The previous setting comes back on destruction, so PyTorch's own
/// OpenMP threads, in the same process as the bindings, are untouched outside
/// the scope. A no-op when no OpenMP runtime is loaded, or when
/// OMP_MAX_ACTIVE_LEVELS, OMP_THREAD_LIMIT or OMP_NUM_THREADS is set in the
/// environment (the user decides then).
class ScopedSerialOpenMp {
 public:
  ScopedSerialOpenMp();
  ~ScopedSerialOpenMp();
  ScopedSerialOpenMp(const ScopedSerialOpenMp&) = delete;
  ScopedSerialOpenMp& operator=(const ScopedSerialOpenMp&) = delete;

 private:
  int saved_levels_ = -1;  // -1: nothing changed
};

/// How many OpenMP regions the calling thread has run directly, without a
/// libgomp team (inside a ScopedSerialOpenMp, or with no OpenMP runtime
/// loaded). For the tests: none after a CHOLMOD factorization would mean that
/// libgomp's GOMP_parallel was called instead of impulse's.
long openmp_regions_run_directly();

}  // namespace impulse
