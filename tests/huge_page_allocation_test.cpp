// The programs' operator new (src/cli/huge_page_allocation.cpp): large blocks start on a 2 MiB
// boundary and carry the kernel's huge-page advice; small ones come from malloc as before.
#include <gtest/gtest.h>

#include "cli/huge_page_allocation.hpp"

#include <cstdint>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace {

using intrude::kOwnOperatorNew;
constexpr auto kHugePage = static_cast<std::uintptr_t>(intrude::kHugePage);

// The VmFlags of the mapping holding `address` in /proc/self/smaps ("" if not found).
std::string vm_flags_of(const void* address) {
  const auto a = reinterpret_cast<std::uintptr_t>(address);
  std::ifstream smaps("/proc/self/smaps");
  std::string line;
  bool inside = false;
  while (std::getline(smaps, line)) {
    const auto dash = line.find('-');
    const auto space = line.find(' ');
    if (dash != std::string::npos && space != std::string::npos && dash < space &&
        line.find_first_not_of("0123456789abcdef") == dash) {
      const std::uintptr_t lo = std::stoull(line.substr(0, dash), nullptr, 16);
      const std::uintptr_t hi = std::stoull(line.substr(dash + 1, space - dash - 1), nullptr, 16);
      inside = lo <= a && a < hi;
    } else if (inside && line.rfind("VmFlags:", 0) == 0) {
      return line.substr(8);
    }
  }
  return "";
}

std::string transparent_huge_pages_mode() {
  std::ifstream f("/sys/kernel/mm/transparent_hugepage/enabled");
  std::string mode;
  std::getline(f, mode);
  return mode;
}

TEST(HugePageAllocation, LargeBlocksStartOnAHugePageWithTheAdvice) {
  if (!kOwnOperatorNew) GTEST_SKIP() << "built with a sanitizer, which keeps its own operator new";
  std::vector<double> large(std::size_t{1} << 20, 1.0);  // 8 MiB
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(large.data()) % kHugePage, 0u);
  double sum = 0.0;
  for (double v : large) sum += v;
  EXPECT_EQ(sum, static_cast<double>(large.size()));
  // "hg" is the mapping's MADV_HUGEPAGE flag; a kernel built without huge pages has no file.
  if (transparent_huge_pages_mode().empty()) GTEST_SKIP() << "no transparent huge pages in this kernel";
  std::istringstream flags(vm_flags_of(large.data()));
  bool advised = false;
  for (std::string flag; flags >> flag;) advised |= flag == "hg";
  EXPECT_TRUE(advised) << "VmFlags:" << vm_flags_of(large.data());
}

TEST(HugePageAllocation, SmallBlocksAndArraysAreOrdinary) {
  if (!kOwnOperatorNew) GTEST_SKIP() << "built with a sanitizer, which keeps its own operator new";
  std::vector<int> empty;
  empty.reserve(0);
  auto* small = new int[3]{1, 2, 3};
  EXPECT_EQ(small[0] + small[1] + small[2], 6);
  delete[] small;
  std::vector<char> bytes(100, 'a');
  EXPECT_EQ(bytes.back(), 'a');
  auto* array = new double[std::size_t{1} << 20];  // 8 MiB through operator new[]
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(array) % kHugePage, 0u);
  array[(std::size_t{1} << 20) - 1] = 2.0;
  delete[] array;
}

}  // namespace
