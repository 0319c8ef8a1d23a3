#pragma once
// What the bed checkpoint and the run checkpoint share: the frame (a magic string, the fields,
// an FNV-1a checksum of everything before it), the file's reading, the section that holds the
// grains and their contacts, and the one consistency check of that section. Each checkpoint
// kind adds only its own fields around the section (bed_checkpoint.cpp, run_checkpoint.cpp).
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "core/particles.hpp"
#include "core/saved_contacts.hpp"
#include "io/byte_codec.hpp"

namespace intrude {

// The checkpoint's bytes; an InputError naming the path if it is not a regular file (a folder,
// or a device that never ends) or cannot be read.
std::string read_checkpoint_file(const std::string& path);

// A reader over the fields between the magic string and the checksum, once both are checked;
// `kind` names the checkpoint in the error ("bed", "run"). `bytes` must outlive the reader.
ByteReader open_checkpoint(const std::string& bytes, const std::string& name, std::string_view magic, std::string_view kind);

// Appends the checksum of everything written so far: the frame's end.
inline void seal_checkpoint(ByteWriter& w) { w.value(fnv1a(w.out.data(), w.out.size())); }

// The grains' arrays in the checkpoint's order, one array a quantity as the file has always held
// them: the positions, the velocity and spin columns of the motion records, the force and
// torque columns of the loads, then the sizes.
template <class P>
auto position_arrays(P& p) {
  return std::array{&p.x, &p.y, &p.z};
}
inline constexpr std::array kMotionColumns{&GrainMotion::vx, &GrainMotion::vy, &GrainMotion::vz,
                                           &GrainMotion::wx, &GrainMotion::wy, &GrainMotion::wz};
template <class P>
auto size_arrays(P& p) {
  return std::array{&p.radius, &p.mass, &p.inv_mass, &p.inv_inertia};
}
inline constexpr std::array kLoadColumns{&GrainLoad::fx, &GrainLoad::fy, &GrainLoad::fz,
                                         &GrainLoad::tx, &GrainLoad::ty, &GrainLoad::tz};

template <class History>
void write_grains_and_contacts(ByteWriter& w, const Particles& p, const SavedContacts<History>& s) {
  for (const auto* a : position_arrays(p)) w.array(*a);
  std::vector<double> column(p.motion.size());
  for (const auto field : kMotionColumns) {
    for (std::size_t i = 0; i < column.size(); ++i) column[i] = p.motion[i].*field;
    w.array(column);
  }
  column.resize(p.load.size());
  for (const auto field : kLoadColumns) {
    for (std::size_t i = 0; i < column.size(); ++i) column[i] = p.load[i].*field;
    w.array(column);
  }
  for (const auto* a : size_arrays(p)) w.array(*a);
  w.array(p.id);
  w.array(p.material);
  w.value(p.next_id());
  w.array(s.pair_low);
  w.array(s.pair_high);
  w.array(s.pair_history);
  w.array(s.body_grain);
  w.array(s.body_index);
  w.array(s.body_history);
}

template <class History>
void read_grains_and_contacts(ByteReader& r, Particles& p, SavedContacts<History>& s) {
  for (auto* a : position_arrays(p)) *a = r.array<double>();
  for (std::size_t k = 0; k < kMotionColumns.size(); ++k) {
    const std::vector<double> column = r.array<double>();
    if (k == 0) p.motion.assign(column.size(), GrainMotion{});
    if (column.size() != p.motion.size()) r.fail("its grain arrays differ in length");
    for (std::size_t i = 0; i < column.size(); ++i) p.motion[i].*kMotionColumns[k] = column[i];
  }
  for (std::size_t k = 0; k < kLoadColumns.size(); ++k) {
    const std::vector<double> column = r.array<double>();
    if (k == 0) p.load.assign(column.size(), GrainLoad{});
    if (column.size() != p.load.size()) r.fail("its grain arrays differ in length");
    for (std::size_t i = 0; i < column.size(); ++i) p.load[i].*kLoadColumns[k] = column[i];
  }
  for (auto* a : size_arrays(p)) *a = r.array<double>();
  if (p.radius.size() == p.motion.size() && p.mass.size() == p.motion.size()) {
    for (std::size_t i = 0; i < p.motion.size(); ++i) {
      p.motion[i].radius = p.radius[i];
      p.motion[i].mass = p.mass[i];
    }
  }
  p.id = r.array<GrainId>();
  p.material = r.array<std::uint8_t>();
  p.set_next_id(r.value<GrainId>());
  s.pair_low = r.array<GrainId>();
  s.pair_high = r.array<GrainId>();
  s.pair_history = r.array<History>();
  s.body_grain = r.array<GrainId>();
  s.body_index = r.array<std::uint16_t>();
  s.body_history = r.array<History>();
}

inline constexpr std::size_t kBodiesUnknown = std::numeric_limits<std::size_t>::max();

// Everything the engine relies on when it takes the grains: equal array lengths, finite values,
// positive sizes and masses, unique ids below the next free id, and contacts between grains
// that exist and, when the checkpoint holds its bodies (n_bodies), with bodies that exist.
template <class History>
void check_grains_and_contacts(const ByteReader& r, const Particles& p, const SavedContacts<History>& s,
                               std::size_t n_bodies = kBodiesUnknown) {
  const std::size_t n = p.id.size();
  auto check_finite = [&](const std::vector<double>& a) {
    if (a.size() != n) r.fail("its grain arrays differ in length");
    for (double v : a) {
      if (!std::isfinite(v)) r.fail("a grain value is not a finite number");
    }
  };
  for (const auto* a : position_arrays(p)) check_finite(*a);
  for (const auto* a : size_arrays(p)) check_finite(*a);
  if (p.motion.size() != n || p.load.size() != n) r.fail("its grain arrays differ in length");
  for (const GrainMotion& m : p.motion) {
    for (const auto field : kMotionColumns) {
      if (!std::isfinite(m.*field)) r.fail("a grain value is not a finite number");
    }
  }
  for (const GrainLoad& l : p.load) {
    for (const auto field : kLoadColumns) {
      if (!std::isfinite(l.*field)) r.fail("a grain value is not a finite number");
    }
  }
  if (p.material.size() != n) r.fail("its grain arrays differ in length");
  for (std::size_t i = 0; i < n; ++i) {
    if (!(p.radius[i] > 0.0 && p.mass[i] > 0.0 && p.inv_mass[i] > 0.0 && p.inv_inertia[i] > 0.0)) {
      r.fail("a grain has a radius or mass that is not > 0");
    }
  }
  std::vector<GrainId> ids = p.id;
  std::sort(ids.begin(), ids.end());
  if (std::adjacent_find(ids.begin(), ids.end()) != ids.end()) r.fail("two grains share an id");
  if (!ids.empty() && ids.back() >= p.next_id()) r.fail("a grain id is not below the next free id");
  const auto exists = [&ids](GrainId g) { return std::binary_search(ids.begin(), ids.end(), g); };
  if (s.pair_high.size() != s.pair_low.size() || s.pair_history.size() != s.pair_low.size() ||
      s.body_index.size() != s.body_grain.size() || s.body_history.size() != s.body_grain.size()) {
    r.fail("its contact arrays differ in length");
  }
  for (std::size_t k = 0; k < s.pair_low.size(); ++k) {
    if (!(s.pair_low[k] < s.pair_high[k] && exists(s.pair_low[k]) && exists(s.pair_high[k]))) {
      r.fail("a contact names a grain that is not in the bed");
    }
  }
  for (std::size_t k = 0; k < s.body_grain.size(); ++k) {
    if (!exists(s.body_grain[k])) r.fail("a contact names a grain that is not in the bed");
    if (n_bodies != kBodiesUnknown && s.body_index[k] >= n_bodies) r.fail("a contact names a body that is absent");
  }
}

}  // namespace intrude
