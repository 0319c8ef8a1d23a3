#pragma once
// The other side of a contact seen by an observer: a grain (by its index in the particle
// arrays) or a body (by its index in the engine's bodies), told apart by a tag rather than by
// the sign of one integer.
#include <cstddef>
#include <cstdint>

namespace intrude {

class ContactPartner {
 public:
  static constexpr ContactPartner grain(std::size_t index) { return {Kind::grain, index}; }
  static constexpr ContactPartner body(std::size_t index) { return {Kind::body, index}; }

  constexpr bool is_grain() const { return kind_ == Kind::grain; }
  constexpr bool is_body() const { return kind_ == Kind::body; }
  // The index among grains or among bodies; which one, is_grain() says.
  constexpr std::size_t index() const { return index_; }
  constexpr bool is_body(std::size_t body_index) const { return is_body() && index_ == body_index; }

 private:
  enum class Kind : std::uint8_t { grain, body };
  constexpr ContactPartner(Kind kind, std::size_t index) : kind_(kind), index_(index) {}
  Kind kind_;
  std::size_t index_;
};

}  // namespace intrude
