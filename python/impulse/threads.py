"""Thread and allocator settings for training on this project's 2-core CPUs
(docs/training.md, "Where an iteration goes", has the measurements).

- OpenBLAS (Debian's libopenblas0-pthread, behind numpy, PyTorch's matrix
  products and CHOLMOD) starts a thread per core whose waits spin; next to
  PyTorch's own thread, or a second data-parallel rank, they take cores from
  the work. One OpenBLAS thread made an iteration 10 % cheaper alone and kept
  two ranks from slowing each other down.
- glibc's malloc hands PyTorch's multi-megabyte tensors fresh pages from the
  kernel each time; tcmalloc (Debian's libtcmalloc-minimal4) keeps them, which
  made an iteration a further 15 % cheaper. An allocator has to be chosen
  before the process starts, so impulse.launch preloads it for its trainers.
"""
import ctypes
import os

TCMALLOC = "/usr/lib/x86_64-linux-gnu/libtcmalloc_minimal.so.4"


def single_threaded_blas():
    """Limit OpenBLAS to one thread, in each of the sonames Debian installs it
    under (numpy and PyTorch call it as libblas.so.3, a library of its own);
    returns how many it found."""
    found = 0
    for name in ("libblas.so.3", "libopenblas.so.0"):
        try:
            ctypes.CDLL(name).openblas_set_num_threads(1)
            found += 1
        except (OSError, AttributeError):  # not installed, or a BLAS that is not OpenBLAS
            continue
    return found


def trainer_environment(environ):
    """The environment for a trainer process: one OpenBLAS thread, tcmalloc
    preloaded where it is installed (an existing LD_PRELOAD is kept first)."""
    env = dict(environ, OPENBLAS_NUM_THREADS="1")
    if os.path.exists(TCMALLOC) and TCMALLOC not in env.get("LD_PRELOAD", ""):
        env["LD_PRELOAD"] = " ".join(p for p in (env.get("LD_PRELOAD", ""), TCMALLOC) if p)
    return env
