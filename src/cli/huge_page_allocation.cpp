// Large blocks on transparent huge pages, for every allocation through operator new in the
// programs that link this file (intrude, its step benchmark and its tests).
//
// At 1e6 grains the engine's arrays are 8-40 MB each, and several are freed and allocated
// again at every neighbour-list rebuild so that the peak memory stays low. On 4 KiB pages a
// rebuild then costs about 10^5 page faults, and the force loop's reads of partners a slab
// away miss the TLB. Debian's kernels run transparent huge pages in "madvise" mode, so the
// kernel backs a block with 2 MiB pages only if asked: blocks of kLargeBlock bytes and more
// are allocated on a 2 MiB boundary and marked MADV_HUGEPAGE. Smaller ones go to malloc as
// before. Where the kernel has huge pages off, the advice is ignored and nothing changes.
//
// Measured on the 1e6-grain scaling bed, 2 threads (docs/performance.md, item 36): page faults
// 2.0e6 -> 3.4e5 per run, a step 70.6 -> 50.2 ms.
#include "cli/huge_page_allocation.hpp"

#include <sys/mman.h>

#include <algorithm>
#include <cstdlib>
#include <new>

#ifndef INTRUDE_SANITIZER_ALLOCATOR
namespace {

using intrude::kHugePage;
using intrude::kLargeBlock;

void* allocate_huge(std::size_t bytes) {
  void* block = nullptr;
  if (posix_memalign(&block, kHugePage, bytes) != 0) return nullptr;
  // Advice only: a kernel without transparent huge pages refuses it, and the block is as good.
  (void)madvise(block, bytes, MADV_HUGEPAGE);
  return block;
}

void* allocate(std::size_t bytes) {
  if (bytes < kLargeBlock) return std::malloc(bytes == 0 ? 1 : bytes);
  return allocate_huge(bytes);
}

// Over-aligned types (the grains' 64-byte load and motion records) take the same way: a huge
// page's boundary is aligned for any of them.
void* allocate_aligned(std::size_t bytes, std::size_t alignment) {
  if (bytes >= kLargeBlock && alignment <= kHugePage) return allocate_huge(bytes);
  void* block = nullptr;
  if (posix_memalign(&block, std::max(alignment, sizeof(void*)), bytes == 0 ? 1 : bytes) != 0) return nullptr;
  return block;
}

}  // namespace

void* operator new(std::size_t bytes) {
  if (void* block = allocate(bytes)) return block;
  throw std::bad_alloc();
}
void* operator new[](std::size_t bytes) { return operator new(bytes); }
void* operator new(std::size_t bytes, std::align_val_t alignment) {
  if (void* block = allocate_aligned(bytes, static_cast<std::size_t>(alignment))) return block;
  throw std::bad_alloc();
}
void* operator new[](std::size_t bytes, std::align_val_t alignment) { return operator new(bytes, alignment); }
// All come from malloc or posix_memalign, so free releases any.
void operator delete(void* block) noexcept { std::free(block); }
void operator delete[](void* block) noexcept { std::free(block); }
void operator delete(void* block, std::size_t) noexcept { std::free(block); }
void operator delete[](void* block, std::size_t) noexcept { std::free(block); }
void operator delete(void* block, std::align_val_t) noexcept { std::free(block); }
void operator delete[](void* block, std::align_val_t) noexcept { std::free(block); }
void operator delete(void* block, std::size_t, std::align_val_t) noexcept { std::free(block); }
void operator delete[](void* block, std::size_t, std::align_val_t) noexcept { std::free(block); }
#endif  // INTRUDE_SANITIZER_ALLOCATOR
