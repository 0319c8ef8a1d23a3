#pragma once
// What the programs' operator new (huge_page_allocation.cpp) promises, for it and its tests.
#include <cstddef>

namespace intrude {

// Blocks of kLargeBlock bytes and more start on a kHugePage boundary, advised MADV_HUGEPAGE.
inline constexpr std::size_t kHugePage = std::size_t{2} << 20;
inline constexpr std::size_t kLargeBlock = std::size_t{4} << 20;

// A sanitizer brings its own operator new, which must stay in charge (it knows nothing of huge
// pages, and needs not): under one, huge_page_allocation.cpp defines nothing.
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define INTRUDE_SANITIZER_ALLOCATOR 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer) || __has_feature(memory_sanitizer)
#define INTRUDE_SANITIZER_ALLOCATOR 1
#endif
#endif
#ifdef INTRUDE_SANITIZER_ALLOCATOR
inline constexpr bool kOwnOperatorNew = false;
#else
inline constexpr bool kOwnOperatorNew = true;
#endif

}  // namespace intrude
