// A run checkpoint carries the plate (format version 3): its side axis and half size come
// back bit for bit; a version-2 file (the bodies without them) and a plate whose size is not
// a finite number are refused with a clear reason.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <string>

#include "contact/hertz_history.hpp"
#include "core/error.hpp"
#include "io/byte_codec.hpp"
#include "io/run_checkpoint.hpp"

namespace intrude {
namespace {

namespace fs = std::filesystem;
using History = HertzHistoryLaw::History;

std::string checkpoint_bytes(const Body& plate) {
  RunCheckpoint<History> c;
  c.stage = RunStage::intrusion;
  c.fingerprint = "plate test";
  c.v0_m_s = 0.5;
  c.bodies = {Body::plane({0, 0, 0}, {0, 0, 1}), plate};
  // One file per process: ctest runs the tests of this file side by side.
  const fs::path path = fs::temp_directory_path() / ("intrude_plate_checkpoint_" + std::to_string(::getpid()) + ".checkpoint");
  fs::remove(path);
  write_run_checkpoint<History>(path.string(), c);
  std::ifstream in(path, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), {});
  fs::remove(path);
  return bytes;
}

void reseal(std::string& b) {
  const std::uint64_t sum = fnv1a(b.data(), b.size() - 8);
  std::memcpy(b.data() + b.size() - 8, &sum, 8);
}

std::string refusal(const std::string& bytes) {
  try {
    read_run_checkpoint_from_bytes<History>(bytes, "plate.checkpoint");
  } catch (const InputError& e) {
    return e.what();
  }
  return "(accepted)";
}

const Body kPlate = Body::plate({0.001, 0.0, 0.03}, {std::sqrt(0.5), 0.0, -std::sqrt(0.5)}, {std::sqrt(0.5), 0.0, std::sqrt(0.5)},
                                {0.04, 0.02, 0.004});

TEST(PlateCheckpoint, PlateComesBackBitForBit) {
  const RunCheckpoint<History> back = read_run_checkpoint_from_bytes<History>(checkpoint_bytes(kPlate), "plate.checkpoint");
  ASSERT_EQ(back.bodies.size(), 2u);
  const Body& b = back.bodies[1];
  EXPECT_EQ(b.shape, BodyShape::plate);
  EXPECT_EQ(std::memcmp(&b.side_axis, &kPlate.side_axis, sizeof(Vec3)), 0);
  EXPECT_EQ(std::memcmp(&b.half_size, &kPlate.half_size, sizeof(Vec3)), 0);
  EXPECT_EQ(std::memcmp(&b.axis, &kPlate.axis, sizeof(Vec3)), 0);
  EXPECT_EQ(b.closest({0.0, 0.0, 0.0}).distance, kPlate.closest({0.0, 0.0, 0.0}).distance);
}

TEST(PlateCheckpoint, OldFormatAndBadPlateAreRefused) {
  const std::string good = checkpoint_bytes(kPlate);
  ASSERT_EQ(refusal(good), "(accepted)");
  std::string old = good;
  const std::uint32_t two = 2;  // the format before the plate
  std::memcpy(old.data() + 12, &two, sizeof(two));
  reseal(old);
  EXPECT_NE(refusal(old).find("another format version"), std::string::npos) << refusal(old);

  // The half size's three doubles are found by their bytes; a NaN in them is refused.
  std::string bad = good;
  const std::string pattern(reinterpret_cast<const char*>(&kPlate.half_size), sizeof(Vec3));
  const auto at = bad.find(pattern);
  ASSERT_NE(at, std::string::npos);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::memcpy(bad.data() + at + 8, &nan, sizeof(nan));
  reseal(bad);
  EXPECT_NE(refusal(bad).find("not a finite number"), std::string::npos) << refusal(bad);
}

}  // namespace
}  // namespace intrude
