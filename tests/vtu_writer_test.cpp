// The VTU snapshot holds one vertex per grain with id, radius, velocity and speed.
#include <gtest/gtest.h>

#include <sstream>

#include "io/vtu_writer.hpp"

namespace intrude {
namespace {

TEST(VtuWriter, GrainsAsVerticesWithPointData) {
  Particles p;
  p.add({{0.1, 0.2, 0.3}, {3.0, 0.0, 4.0}, {}, 0.001, 3000.0, 0});
  p.add({{-0.1, 0.0, 0.05}, {}, {}, 0.0015, 3000.0, 0});
  const std::string vtu = grains_vtu(p);
  EXPECT_NE(vtu.find("<Piece NumberOfPoints=\"2\" NumberOfCells=\"2\">"), std::string::npos);
  for (const char* name : {"Name=\"id\"", "Name=\"radius\"", "Name=\"velocity\"", "Name=\"speed\"", "Name=\"types\""}) {
    EXPECT_NE(vtu.find(name), std::string::npos) << name;
  }
  // The speed of the first grain is |(3, 0, 4)| = 5; its position is written as given.
  const auto speed_at = vtu.find("Name=\"speed\"");
  std::istringstream after(vtu.substr(vtu.find('\n', speed_at) + 1));
  double first_speed = 0.0;
  after >> first_speed;
  EXPECT_DOUBLE_EQ(first_speed, 5.0);
  EXPECT_NE(vtu.find("0.1 0.2 0.3\n"), std::string::npos);
  EXPECT_EQ(vtu.substr(vtu.size() - 11), "</VTKFile>\n");
}

}  // namespace
}  // namespace intrude
