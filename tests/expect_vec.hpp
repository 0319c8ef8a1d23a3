#pragma once
// A vector compared component by component, for the geometry tests.
#include <gtest/gtest.h>

#include "core/vec3.hpp"

namespace intrude::test {

inline void expect_vec(const Vec3& got, const Vec3& want, double tol = 1e-14) {
  EXPECT_NEAR(got.x, want.x, tol);
  EXPECT_NEAR(got.y, want.y, tol);
  EXPECT_NEAR(got.z, want.z, tol);
}

}  // namespace intrude::test
