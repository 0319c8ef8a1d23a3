#include "protocol/stress_map.hpp"

#include <fmt/format.h>

#include <algorithm>

#include "core/error.hpp"

namespace intrude {

namespace {

Vec3 to_world(const Vec3& local, const Vec3& x, const Vec3& z) { return x * local.x + cross(z, x) * local.y + z * local.z; }

struct PatchStress {
  Vec3 centre, normal, velocity, force;
  double sigma_n, area;
  Vec3 tau;
};

// A patch in one window: in the world frame at the window's end; sigma_n > 0 is compression
// (the grains push into the face), tau the rest of the force per area.
PatchStress patch_stress(const StressMapProbe& probe, const StressWindow& w, std::size_t k) {
  const SurfacePatch& p = probe.patches().patches[k];
  PatchStress out;
  out.centre = w.origin + to_world(p.centre, w.side_axis, w.axis);
  out.normal = to_world(p.normal, w.side_axis, w.axis);
  out.velocity = w.velocity + cross(w.angular_velocity, out.centre - w.origin);
  out.force = w.force_N[k];
  out.area = p.area_m2;
  const double fn = dot(out.force, out.normal);
  out.sigma_n = 0.0 - fn / p.area_m2;  // not -0 where nothing touches
  out.tau = (out.force - out.normal * fn) * (1.0 / p.area_m2);
  return out;
}

}  // namespace

StressMapProbe::StressMapProbe(std::size_t body, SurfacePatches patches, std::vector<std::pair<double, double>> windows, double dt)
    : body_(body), patches_(std::move(patches)), windows_(std::move(windows)), dt_(dt) {
  open_.force_N.assign(patches_.patches.size(), Vec3{});
  open_.torque_N_m.assign(patches_.patches.size(), Vec3{});
  open_.contacts.assign(patches_.patches.size(), 0.0);
}

void StressMapProbe::sample(const StateView& s) {
  while (next_ < windows_.size() && s.time_s > windows_[next_].second) ++next_;  // a window without steps
  if (next_ >= windows_.size() || !(s.time_s > windows_[next_].first)) return;
  const Body& b = s.bodies[body_];
  const Vec3 x = b.side_axis, y = b.own_y(), z = b.axis;
  for (const BodyContactRecord& c : s.body_contacts) {
    const Vec3 r = c.point - b.origin;
    const std::size_t k = patches_.patch_of({dot(r, x), dot(r, y), dot(r, z)}, {dot(c.normal, x), dot(c.normal, y), dot(c.normal, z)});
    open_.force_N[k] += c.force_on_body_N;
    open_.torque_N_m[k] += cross(r, c.force_on_body_N);
    open_.contacts[k] += 1.0;
  }
  ++open_.steps;
  // The window's last step: its means, and the plate as it is now.
  // The window's last step: the next one's time, as the engine will compute it, lies beyond it.
  if (static_cast<double>(s.step + 1) * dt_ > windows_[next_].second) {
    StressWindow w = open_;
    w.segment = next_;
    w.from_s = windows_[next_].first;
    w.to_s = windows_[next_].second;
    const double inv = 1.0 / static_cast<double>(w.steps);
    for (Vec3& f : w.force_N) f *= inv;
    for (Vec3& t : w.torque_N_m) t *= inv;
    for (double& n : w.contacts) n *= inv;
    w.origin = b.origin, w.side_axis = b.side_axis, w.axis = b.axis, w.velocity = b.velocity, w.angular_velocity = b.angular_velocity;
    done_.push_back(std::move(w));
    open_.steps = 0;
    std::fill(open_.force_N.begin(), open_.force_N.end(), Vec3{});
    std::fill(open_.torque_N_m.begin(), open_.torque_N_m.end(), Vec3{});
    std::fill(open_.contacts.begin(), open_.contacts.end(), 0.0);
    ++next_;
  }
}

std::vector<double> StressMapProbe::state() const {
  std::vector<double> out{static_cast<double>(next_), static_cast<double>(open_.steps), static_cast<double>(done_.size())};
  auto put = [&](const Vec3& v) { out.insert(out.end(), {v.x, v.y, v.z}); };
  auto put_window = [&](const StressWindow& w) {
    out.insert(out.end(), {static_cast<double>(w.segment), w.from_s, w.to_s, static_cast<double>(w.steps)});
    for (const Vec3& f : w.force_N) put(f);
    for (const Vec3& t : w.torque_N_m) put(t);
    out.insert(out.end(), w.contacts.begin(), w.contacts.end());
    for (const Vec3* v : {&w.origin, &w.side_axis, &w.axis, &w.velocity, &w.angular_velocity}) put(*v);
  };
  for (const StressWindow& w : done_) put_window(w);
  put_window(open_);
  return out;
}

void StressMapProbe::restore(const std::vector<double>& state, const std::string& name) {
  const std::size_t n = patches_.patches.size();
  const std::size_t per_window = 4 + 6 * n + n + 15;
  if (state.size() < 3) throw InputError(name, "(stress map state)", "is truncated");
  const auto n_done = static_cast<std::size_t>(state[2]);
  if (state.size() != 3 + (n_done + 1) * per_window || static_cast<std::size_t>(state[0]) > windows_.size()) {
    throw InputError(name, "(stress map state)", "does not fit this plate's patches and path");
  }
  next_ = static_cast<std::size_t>(state[0]);
  std::size_t at = 3;
  auto get = [&] { return Vec3{state[at], state[at + 1], state[at + 2]}; };
  auto take_window = [&] {
    StressWindow w;
    w.segment = static_cast<std::size_t>(state[at]), w.from_s = state[at + 1], w.to_s = state[at + 2];
    w.steps = static_cast<std::uint64_t>(state[at + 3]);
    at += 4;
    for (std::size_t k = 0; k < n; ++k, at += 3) w.force_N.push_back(get());
    for (std::size_t k = 0; k < n; ++k, at += 3) w.torque_N_m.push_back(get());
    w.contacts.assign(state.begin() + static_cast<std::ptrdiff_t>(at), state.begin() + static_cast<std::ptrdiff_t>(at + n));
    at += n;
    for (Vec3* v : {&w.origin, &w.side_axis, &w.axis, &w.velocity, &w.angular_velocity}) {
      *v = get();
      at += 3;
    }
    return w;
  };
  done_.clear();
  for (std::size_t k = 0; k < n_done; ++k) done_.push_back(take_window());
  open_ = take_window();
}

std::string stress_map_csv(const StressMapProbe& probe, double surface_z_m) {
  std::string out =
      "segment,from_s,to_s,face,patch,centre_x_m,centre_y_m,centre_z_m,centre_depth_m,normal_x,normal_y,normal_z,area_m2,v_x_m_s,"
      "v_y_m_s,v_z_m_s,sigma_n_Pa,tau_x_Pa,tau_y_Pa,tau_z_Pa,force_x_N,force_y_N,force_z_N,torque_x_Nm,torque_y_Nm,torque_z_Nm,"
      "contacts\n";
  for (std::size_t w = 0; w < probe.done().size(); ++w) {
    const StressWindow& win = probe.done()[w];
    for (std::size_t k = 0; k < probe.patches().patches.size(); ++k) {
      const PatchStress p = patch_stress(probe, win, k);
      out += fmt::format("{},{:.9g},{:.9g},{},{},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},"
                         "{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.4g}\n",
                         win.segment, win.from_s, win.to_s, probe.patches().patches[k].face, k, p.centre.x, p.centre.y, p.centre.z,
                         surface_z_m - p.centre.z, p.normal.x, p.normal.y, p.normal.z, p.area, p.velocity.x, p.velocity.y,
                         p.velocity.z, p.sigma_n, p.tau.x, p.tau.y, p.tau.z, p.force.x, p.force.y, p.force.z, win.torque_N_m[k].x,
                         win.torque_N_m[k].y, win.torque_N_m[k].z, win.contacts[k]);
    }
  }
  return out;
}

std::string stress_map_vtu(const StressMapProbe& probe, std::size_t window) {
  const StressWindow& win = probe.done()[window];
  const auto& patches = probe.patches().patches;
  std::string out = "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">\n";
  out += "<UnstructuredGrid>\n<FieldData>\n<DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" format=\"ascii\">\n";
  out += fmt::format("{:.17g}\n</DataArray>\n</FieldData>\n", win.to_s);
  std::size_t n_points = 0;
  for (const SurfacePatch& p : patches) n_points += static_cast<std::size_t>(p.corner_count);
  out += fmt::format("<Piece NumberOfPoints=\"{}\" NumberOfCells=\"{}\">\n", n_points, patches.size());
  out += "<Points>\n<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (const SurfacePatch& p : patches) {
    for (int c = 0; c < p.corner_count; ++c) {
      const Vec3 q = win.origin + to_world(p.corners[static_cast<std::size_t>(c)], win.side_axis, win.axis);
      out += fmt::format("{:.9g} {:.9g} {:.9g}\n", q.x, q.y, q.z);
    }
  }
  out += "</DataArray>\n</Points>\n<Cells>\n<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
  std::size_t at = 0;
  for (const SurfacePatch& p : patches) {
    for (int c = 0; c < p.corner_count; ++c) {
      out += fmt::format("{}", at++);
      out += c + 1 < p.corner_count ? " " : "\n";
    }
  }
  out += "</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
  at = 0;
  for (const SurfacePatch& p : patches) out += fmt::format("{}\n", at += static_cast<std::size_t>(p.corner_count));
  out += "</DataArray>\n<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n";
  for (const SurfacePatch& p : patches) out += p.corner_count == 3 ? "5\n" : "9\n";  // VTK_TRIANGLE, VTK_QUAD
  out += "</DataArray>\n</Cells>\n<CellData Scalars=\"sigma_n_Pa\" Vectors=\"tau_Pa\">\n";
  out += "<DataArray type=\"Float64\" Name=\"sigma_n_Pa\" format=\"ascii\">\n";
  for (std::size_t k = 0; k < patches.size(); ++k) out += fmt::format("{:.6g}\n", patch_stress(probe, win, k).sigma_n);
  out += "</DataArray>\n<DataArray type=\"Float64\" Name=\"tau_Pa\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (std::size_t k = 0; k < patches.size(); ++k) {
    const Vec3 t = patch_stress(probe, win, k).tau;
    out += fmt::format("{:.6g} {:.6g} {:.6g}\n", t.x, t.y, t.z);
  }
  out += "</DataArray>\n<DataArray type=\"Float64\" Name=\"contacts\" format=\"ascii\">\n";
  for (std::size_t k = 0; k < patches.size(); ++k) out += fmt::format("{:.4g}\n", win.contacts[k]);
  out += "</DataArray>\n</CellData>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n";
  return out;
}

}  // namespace intrude
