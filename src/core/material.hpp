#pragma once
// An elastic material, as a contact law built from material constants needs it.

namespace intrude {

struct Material {
  double young_modulus = 0.0;  // Pa
  double poisson_ratio = 0.0;  // -
};

}  // namespace intrude
