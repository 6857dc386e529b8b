// Large arrays advised onto transparent huge pages (sim/huge_pages.hpp): the
// contents are those of a plain resize, and the kernel records the advice.
#include <cstdint>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "sim/huge_pages.hpp"

namespace impulse {
namespace {

/// The VmFlags line of the /proc/self/smaps mapping that holds `address`
/// ("" when none is found).
std::string vm_flags_of(const void* address) {
  const auto at = reinterpret_cast<std::uintptr_t>(address);
  std::ifstream smaps("/proc/self/smaps");
  std::string line;
  bool inside = false;
  while (std::getline(smaps, line)) {
    std::uintptr_t begin = 0, end = 0;
    char dash = 0;
    std::istringstream range(line);
    if (range >> std::hex >> begin >> dash >> end && dash == '-' && line.find(':') > line.find(' ')) {
      inside = begin <= at && at < end;
      continue;
    }
    if (inside && line.rfind("VmFlags:", 0) == 0) return line;
  }
  return "";
}

TEST(HugePages, ResizeKeepsTheOldElementsAndZeroesTheNew) {
  std::vector<double> v = {1.5, -2.0, 3.25};
  const std::size_t n = (kHugePageArrayBytes / sizeof(double)) * 2;
  resize_on_huge_pages(&v, n);
  ASSERT_EQ(v.size(), n);
  EXPECT_EQ(v[0], 1.5);
  EXPECT_EQ(v[1], -2.0);
  EXPECT_EQ(v[2], 3.25);
  EXPECT_EQ(v[3], 0.0);
  EXPECT_EQ(v[n - 1], 0.0);
  resize_on_huge_pages(&v, 2);  // shrinking is a plain resize
  ASSERT_EQ(v.size(), 2u);
  EXPECT_EQ(v[1], -2.0);
}

TEST(HugePages, SmallArraysAreAPlainResize) {
  std::vector<int> v = {7};
  resize_on_huge_pages(&v, 1000);
  ASSERT_EQ(v.size(), 1000u);
  EXPECT_EQ(v[0], 7);
  EXPECT_EQ(v[999], 0);
  std::vector<int> r;
  reserve_on_huge_pages(&r, 1000);
  EXPECT_GE(r.capacity(), 1000u);
  EXPECT_TRUE(r.empty());
}

TEST(HugePages, TheKernelRecordsTheAdviceOnALargeArray) {
  std::ifstream thp("/sys/kernel/mm/transparent_hugepage/enabled");
  std::string modes;
  std::getline(thp, modes);
  if (modes.empty() || modes.find("[never]") != std::string::npos)
    GTEST_SKIP() << "transparent huge pages are off on this kernel";
  std::vector<double> v;
  resize_on_huge_pages(&v, (kHugePageArrayBytes / sizeof(double)) * 4);
  const std::string flags = vm_flags_of(v.data() + v.size() / 2);
  ASSERT_FALSE(flags.empty()) << "no mapping found for the array in /proc/self/smaps";
  EXPECT_NE(flags.find(" hg"), std::string::npos) << "no MADV_HUGEPAGE on the array: " << flags;

  std::vector<double> plain(v.size());
  const std::string plain_flags = vm_flags_of(plain.data() + plain.size() / 2);
  EXPECT_EQ(plain_flags.find(" hg"), std::string::npos) << "a plain vector is advised too: " << plain_flags;
}

}  // namespace
}  // namespace impulse
