#pragma once
// One thread's share of a colour's slabs in a step, the index range [front, back) in one atomic
// word: its own thread takes slabs from the front, a thread that has finished its own share
// takes the rest from the back. Every index is handed out exactly once, whoever takes it. The
// claims only divide the work (what a slab computes does not depend on who computes it); the
// barrier after the colour orders the slabs' writes, so relaxed ordering suffices.
#include <atomic>
#include <cstddef>
#include <cstdint>

namespace intrude {

struct alignas(64) SlabClaims {
  std::atomic<std::uint64_t> front_back{0};

  SlabClaims() = default;
  // Copies start empty (vectors of claims are resized between steps, never copied in use).
  SlabClaims(const SlabClaims&) : front_back(0) {}
  SlabClaims& operator=(const SlabClaims&) = delete;

  void reset(std::size_t front, std::size_t back) {
    front_back.store(front | (static_cast<std::uint64_t>(back) << 32), std::memory_order_relaxed);
  }
  bool take_front(std::size_t& k) { return take(k, true); }
  bool take_back(std::size_t& k) { return take(k, false); }

 private:
  bool take(std::size_t& k, bool front) {
    std::uint64_t fb = front_back.load(std::memory_order_relaxed);
    for (;;) {
      const std::uint64_t f = fb & 0xffffffffu, b = fb >> 32;
      if (f >= b) return false;
      const std::uint64_t next = front ? (f + 1) | (b << 32) : f | ((b - 1) << 32);
      if (front_back.compare_exchange_weak(fb, next, std::memory_order_relaxed)) {
        k = static_cast<std::size_t>(front ? f : b - 1);
        return true;
      }
    }
  }
};

}  // namespace intrude
