/* impulse: the program's launcher. It runs impulse-main, the program itself,
 * from its own directory with the same arguments, after adding four of glibc's
 * malloc tunables to GLIBC_TUNABLES:
 *
 * - glibc.malloc.hugetlb=1. glibc's malloc (2.35+) then advises its heap and
 *   its mmap'd blocks onto transparent huge pages (madvise(MADV_HUGEPAGE)), so
 *   that the first touch of fresh memory costs one page fault per 2 MiB
 *   instead of per 4 KiB. A run's first touches are spread over many
 *   allocations (the network's matrices, HDF5's buffers, CHOLMOD's workspace),
 *   which sim/huge_pages.hpp's advice on the largest arrays does not reach.
 *   Measured: docs/performance.md, "The heap on huge pages".
 * - glibc.malloc.mmap_threshold=33554432 (32 MiB, the largest glibc takes).
 *   Blocks under it come from malloc's heaps instead of a mapping of their
 *   own. The kernel backs only whole, aligned 2 MiB ranges of a mapping with
 *   huge pages, so a block of a few MiB mapped on its own got one huge page or
 *   none; a heap is one mapping that blocks share and reuse.
 * - glibc.malloc.trim_threshold=67108864 (64 MiB): free memory at the top of
 *   a heap is given back to the system only past it. A fixed mmap threshold
 *   turns off glibc's own raising of both thresholds, which reaches 32 and 64
 *   MiB after a process frees its first large block; without the trim
 *   threshold the heap shrank and grew again within each step (the
 *   Armadillo's `ie` steps 0.6-1.8 % slower). The two set from the start
 *   what glibc would reach.
 * - glibc.malloc.top_pad=33554432 (32 MiB): a heap grows by that much more
 *   than it needs (128 KiB by default). Memory a heap has just grown by is
 *   touched first, and while the aligned 2 MiB range it lies in is not yet
 *   wholly inside the heap it gets 4 KiB pages; grown 32 MiB at a time, the
 *   ranges are whole before they are touched. What stays untouched costs no
 *   memory (the Armadillo's peak grew by 2-5 MB).
 *
 * Together, a 20-step cloth_torus momentum-gnn run's page faults went from
 * about 2,200 to 700-1,100 (docs/performance.md, "HDF5 linked statically,
 * and malloc's blocks on its heaps").
 *
 * glibc reads tunables only from the environment when a process starts. This
 * launcher is plain C on libc alone, so it costs about a millisecond;
 * impulse-main re-executing itself would load its libraries twice.
 *
 * A tunable that GLIBC_TUNABLES already names is left as it is
 * (glibc.malloc.hugetlb=0 turns the first off).
 *
 * Exit status 127 (and a message naming the path) when impulse-main cannot be
 * started; otherwise impulse-main's own. */
#include <errno.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

/* Each "name=value" is added to GLIBC_TUNABLES unless it names the tunable. */
static const char* const kTunables[] = {"glibc.malloc.hugetlb=1", "glibc.malloc.mmap_threshold=33554432",
                                        "glibc.malloc.trim_threshold=67108864", "glibc.malloc.top_pad=33554432"};

/* Appends `setting` to GLIBC_TUNABLES when its name is not there yet. */
static void add_tunable(const char* setting) {
  const char* tunables = getenv("GLIBC_TUNABLES");
  const size_t name_length = strcspn(setting, "=");
  char name[64];
  if (name_length >= sizeof name) return;
  memcpy(name, setting, name_length);
  name[name_length] = '\0';
  if (tunables != NULL && strstr(tunables, name) != NULL) return;
  const size_t length = (tunables ? strlen(tunables) + 1 : 0) + strlen(setting) + 1;
  char* value = malloc(length);
  if (value == NULL) return;
  if (tunables != NULL && *tunables != '\0')
    snprintf(value, length, "%s:%s", tunables, setting);
  else
    snprintf(value, length, "%s", setting);
  setenv("GLIBC_TUNABLES", value, 1);
  free(value);
}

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
  for (size_t i = 0; i < sizeof kTunables / sizeof kTunables[0]; ++i) add_tunable(kTunables[i]);
  execv(program, argv);
  fprintf(stderr, "impulse: cannot run %s: %s\n", program, strerror(errno));
  return 127;
}
