#pragma once
// Frees a vector's storage. `v = {}` does not: it picks the initializer-list assignment, which
// empties the vector and keeps its capacity.
#include <vector>

namespace intrude {

template <class T, class Allocator>
void release_storage(std::vector<T, Allocator>& v) {
  std::vector<T, Allocator>().swap(v);
}

}  // namespace intrude
