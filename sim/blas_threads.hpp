#pragma once
// How many threads the BLAS under CHOLMOD may start.
//
// OpenBLAS (libopenblas0-pthread, the Debian BLAS impulse installs) starts one
// pthread per core, and its threads spin while they wait. Beside TBB's workers
// (element assembly) or another process they take the cores' time from the work:
// measured on this 2-core machine (issue 24, docs/performance.md), one OpenBLAS
// thread made `ie` on the Armadillo 1.1x faster with the machine idle and 1.5x
// with one other busy process, and a cloth_torus factorization 84 -> 40 ms beside a
// training job; it was never slower. The impulse program therefore runs BLAS on
// one thread.
namespace impulse {

/// Limits the loaded BLAS to one thread when it is OpenBLAS (found by name at run
/// time, so impulse does not link OpenBLAS itself). Returns false when the BLAS has
/// no such setting (the reference BLAS is single-threaded anyway). An explicit
/// OPENBLAS_NUM_THREADS in the environment is left as the user set it.
bool use_single_threaded_blas();

}  // namespace impulse
