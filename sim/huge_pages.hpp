#pragma once
// Large arrays on transparent huge pages. The first touch of every 4 KiB page
// of fresh memory is a page fault; a step of the Armadillo with `ie` touches
// about 350 MB for the first time (its stencil Hessians, the sparse layout,
// the factor): 88k minor faults, each a trap into this paravirtualized guest's
// kernel (docs/performance.md, "Huge pages for the first step"). With
// madvise(MADV_HUGEPAGE) on a range before it is touched, Linux backs it with
// 2 MiB pages where it can (THP "madvise" mode, Debian's default), one fault
// for 512 small ones. The data and its layout are unchanged.
#include <sys/mman.h>

#include <cstddef>
#include <cstdint>
#include <vector>

namespace impulse {

/// Arrays smaller than this stay on ordinary pages (a huge page is 2 MiB).
inline constexpr std::size_t kHugePageArrayBytes = std::size_t(8) << 20;

/// Asks for huge pages on the 2 MiB-aligned part of [data, data + bytes). A
/// hint: where the kernel has THP off, or no huge page free, nothing changes.
inline void advise_huge_pages(void* data, std::size_t bytes) {
  constexpr std::uintptr_t huge = std::uintptr_t(2) << 20;
  const auto begin = reinterpret_cast<std::uintptr_t>(data);
  const std::uintptr_t first = (begin + huge - 1) & ~(huge - 1), last = (begin + bytes) & ~(huge - 1);
  if (last > first) ::madvise(reinterpret_cast<void*>(first), last - first, MADV_HUGEPAGE);
}

/// v->reserve(n), with a fresh buffer of n elements advised onto huge pages
/// before anything is written to it when it is large.
template <typename T>
void reserve_on_huge_pages(std::vector<T>* v, std::size_t n) {
  if (n * sizeof(T) >= kHugePageArrayBytes && n > v->capacity()) {
    std::vector<T> fresh;
    fresh.reserve(n);  // untouched memory (glibc maps large blocks fresh)
    advise_huge_pages(fresh.data(), n * sizeof(T));
    fresh.assign(v->begin(), v->end());
    v->swap(fresh);
  }
  v->reserve(n);
}

/// v->resize(n) (new elements value-initialized) into a buffer reserved as above.
template <typename T>
void resize_on_huge_pages(std::vector<T>* v, std::size_t n) {
  reserve_on_huge_pages(v, n);
  v->resize(n);
}

}  // namespace impulse
