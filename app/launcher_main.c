/* impulse: the program's launcher. It runs impulse-main, the program itself,
 * from its own directory with the same arguments, after adding
 * glibc.malloc.hugetlb=1 to GLIBC_TUNABLES.
 *
 * glibc's malloc (2.35+) can advise its heap and its mmap'd blocks onto
 * transparent huge pages (madvise(MADV_HUGEPAGE)), so that the first touch of
 * fresh memory costs one page fault per 2 MiB instead of per 4 KiB, but it
 * reads that tunable only from the environment when a process starts. A run's
 * first touches are spread over many allocations (the network's matrices,
 * HDF5's buffers, CHOLMOD's workspace), which sim/huge_pages.hpp's advice on
 * the largest arrays does not reach. Measured: docs/performance.md, "The heap
 * on huge pages". This launcher is plain C on libc alone, so it costs about a
 * millisecond; impulse-main re-executing itself would load its 68 libraries
 * twice (65 ms).
 *
 * A GLIBC_TUNABLES that already names glibc.malloc.hugetlb is left as it is
 * (glibc.malloc.hugetlb=0 turns this off).
 *
 * Exit status 127 (and a message naming the path) when impulse-main cannot be
 * started; otherwise impulse-main's own. */
#include <errno.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static const char kTunable[] = "glibc.malloc.hugetlb";

int main(int argc, char** argv) {
  (void)argc;
  char self[PATH_MAX];
  const ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
  if (n <= 0) {
    fprintf(stderr, "impulse: cannot find its own path (/proc/self/exe): %s\n", strerror(errno));
    return 127;
  }
  self[n] = '\0';
  char* slash = strrchr(self, '/');
  char program[PATH_MAX];
  if (slash == NULL ||
      snprintf(program, sizeof program, "%.*s/impulse-main", (int)(slash - self), self) >= (int)sizeof program) {
    fprintf(stderr, "impulse: its own path is too long: %s\n", self);
    return 127;
  }
  const char* tunables = getenv("GLIBC_TUNABLES");
  if (tunables == NULL || strstr(tunables, kTunable) == NULL) {
    const size_t length = (tunables ? strlen(tunables) + 1 : 0) + sizeof kTunable + 2;
    char* value = malloc(length);
    if (value != NULL) {
      if (tunables != NULL && *tunables != '\0')
        snprintf(value, length, "%s:%s=1", tunables, kTunable);
      else
        snprintf(value, length, "%s=1", kTunable);
      setenv("GLIBC_TUNABLES", value, 1);
      free(value);
    }
  }
  execv(program, argv);
  fprintf(stderr, "impulse: cannot run %s: %s\n", program, strerror(errno));
  return 127;
}
