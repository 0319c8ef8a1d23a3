#pragma once
// Records from every rank, put in the one-rank run's order (docs/mpi-design.md section 6): each
// rank's records ascend by a key that every rank computes the same way (a grain's order key,
// or a contact's owner key and entry), no key is on two ranks, and the merge at the root is the
// order a single rank would have visited them in. A fold over the merged records, done at the
// root and broadcast as bytes, is then the one-rank fold to the bit, for any rank count: no
// partial sums per rank, whose order would depend on the cut.
#include <cstring>
#include <string>
#include <type_traits>
#include <vector>

#include "core/error.hpp"
#include "engine/exchange.hpp"

namespace intrude {

template <class Record>
Bytes bytes_of_records(std::span<const Record> records) {
  static_assert(std::is_trivially_copyable_v<Record>);
  Bytes b(records.size_bytes());
  if (!records.empty()) std::memcpy(b.data(), records.data(), records.size_bytes());
  return b;
}

template <class Record>
std::vector<Record> records_of_bytes(const Bytes& bytes) {
  static_assert(std::is_trivially_copyable_v<Record>);
  if (bytes.size() % sizeof(Record) != 0) throw RunError("records_of_bytes: a message is not a whole number of records");
  std::vector<Record> records(bytes.size() / sizeof(Record));
  if (!records.empty()) std::memcpy(records.data(), bytes.data(), bytes.size());
  return records;
}

// The lists merged by key(record). Throws RunError if a list does not ascend strictly or two
// lists hold the same key: either would make the order depend on the cut.
template <class Record, class KeyOf>
std::vector<Record> merge_in_key_order(const std::vector<std::vector<Record>>& lists, KeyOf key) {
  std::size_t total = 0;
  for (const auto& l : lists) {
    total += l.size();
    for (std::size_t k = 1; k < l.size(); ++k) {
      if (!(key(l[k - 1]) < key(l[k]))) throw RunError("merge_in_key_order: a rank's records do not ascend by key");
    }
  }
  std::vector<Record> merged;
  merged.reserve(total);
  std::vector<std::size_t> head(lists.size(), 0);
  while (merged.size() < total) {
    std::size_t best = lists.size();
    for (std::size_t r = 0; r < lists.size(); ++r) {
      if (head[r] == lists[r].size()) continue;
      if (best == lists.size() || key(lists[r][head[r]]) < key(lists[best][head[best]])) {
        best = r;
      } else if (!(key(lists[best][head[best]]) < key(lists[r][head[r]]))) {
        throw RunError("merge_in_key_order: two ranks hold the same key");
      }
    }
    merged.push_back(lists[best][head[best]++]);
  }
  return merged;
}

// Every rank's records at `root`, merged in key order; the other ranks get an empty list.
template <class Record, class KeyOf>
std::vector<Record> gather_in_key_order(Exchange& exchange, int root, std::span<const Record> mine, KeyOf key) {
  std::vector<Bytes> all = exchange.gather(root, bytes_of_records(mine));
  if (exchange.rank() != root) return {};
  std::vector<std::vector<Record>> lists;
  lists.reserve(all.size());
  for (const Bytes& b : all) lists.push_back(records_of_bytes<Record>(b));
  return merge_in_key_order(lists, key);
}

// root's value on every rank, as its bytes.
template <class T>
void broadcast_value(Exchange& exchange, int root, T& value) {
  static_assert(std::is_trivially_copyable_v<T>);
  Bytes b = bytes_of_records(std::span<const T>(&value, 1));
  exchange.broadcast(root, b);
  if (b.size() != sizeof(T)) throw RunError("broadcast_value: the root sent " + std::to_string(b.size()) + " bytes");
  std::memcpy(&value, b.data(), sizeof(T));
}

}  // namespace intrude
