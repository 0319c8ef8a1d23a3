#pragma once
// Angles from the scenario (degrees) as cosine and sine, exact at multiples of 90 degrees so
// that a rod driven straight down (direction -90) moves along -z to the last bit.
#include <cmath>

namespace intrude {

struct CosSin {
  double cos, sin;
};

inline CosSin cos_sin_deg(double deg) {
  const double quarter = deg / 90.0;
  if (quarter == std::round(quarter)) {
    switch (((static_cast<long>(quarter) % 4) + 4) % 4) {
      case 0: return {1.0, 0.0};
      case 1: return {0.0, 1.0};
      case 2: return {-1.0, 0.0};
      default: return {0.0, -1.0};
    }
  }
  const double rad = deg * M_PI / 180.0;
  return {std::cos(rad), std::sin(rad)};
}

}  // namespace intrude
