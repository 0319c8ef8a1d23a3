#include "io/lammps_data.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <iterator>
#include <optional>
#include <string_view>
#include <type_traits>
#include <utility>

#include "core/error.hpp"

namespace intrude {

namespace {

std::string_view trim(std::string_view s) {
  const auto first = s.find_first_not_of(" \t\r");
  if (first == std::string_view::npos) return {};
  return s.substr(first, s.find_last_not_of(" \t\r") - first + 1);
}

std::vector<std::string_view> split(std::string_view s) {
  std::vector<std::string_view> out;
  std::size_t at = 0;
  while ((at = s.find_first_not_of(" \t\r", at)) != std::string_view::npos) {
    const std::size_t end = std::min(s.find_first_of(" \t\r", at), s.size());
    out.push_back(s.substr(at, end - at));
    at = end;
  }
  return out;
}

template <class T>
std::optional<T> parse(std::string_view s) {
  T value{};
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
  if (ec != std::errc{} || end != s.data() + s.size()) return std::nullopt;
  if constexpr (std::is_floating_point_v<T>) {
    if (!std::isfinite(value)) return std::nullopt;
  }
  return value;
}

// Section names are words; every header and body line starts with a number.
bool starts_with_number(std::string_view s) {
  const char c = s.front();
  return (c >= '0' && c <= '9') || c == '-' || c == '+' || c == '.';
}

class Reader {
 public:
  explicit Reader(std::string path) : path_(std::move(path)) {}

  [[noreturn]] void fail(std::size_t line, std::string_view text, const std::string& allowed) const {
    std::string shown(trim(text));
    if (shown.size() > 60) shown = shown.substr(0, 57) + "...";
    throw InputError(path_, "line " + std::to_string(line) + ": \"" + shown + '"', allowed);
  }
  [[noreturn]] void fail(const std::string& value, const std::string& allowed) const {
    throw InputError(path_, value, allowed);
  }

 private:
  std::string path_;
};

struct Line {
  std::size_t number;
  std::string_view text;     // the whole line, for messages
  std::string_view content;  // before any '#', trimmed
  std::string_view comment;  // after the first '#', trimmed
};

}  // namespace

namespace {

std::vector<Line> split_lines(const std::string& text) {
  std::vector<Line> lines;
  for (std::size_t at = 0, number = 1; at < text.size(); ++number) {
    const std::size_t end = std::min(text.find('\n', at), text.size());
    const std::string_view whole(text.data() + at, end - at);
    const std::size_t hash = whole.find('#');
    lines.push_back({number, whole, trim(whole.substr(0, hash)),
                     hash == std::string_view::npos ? std::string_view{} : trim(whole.substr(hash + 1))});
    at = end + 1;
  }
  return lines;
}

struct Header {
  std::int64_t n_atoms = 0;
  std::int64_t n_types = 0;  // 0: not given
  std::pair<double, double> box[3];
};

// Everything after the title line up to the first section name; k is left at that name.
Header read_header(const Reader& r, const std::vector<Line>& lines, std::size_t& k) {
  std::optional<std::int64_t> n_atoms;
  std::optional<std::pair<double, double>> box[3];
  Header h;
  for (k = 1; k < lines.size(); ++k) {
    const Line& l = lines[k];
    if (l.content.empty()) continue;
    if (!starts_with_number(l.content)) break;
    const auto t = split(l.content);
    if (t.size() == 2 && t[1] == "atoms") {
      n_atoms = parse<std::int64_t>(t[0]);
      if (!n_atoms || *n_atoms < 0) r.fail(l.number, l.text, "the atom count must be a non-negative integer");
    } else if (t.size() == 3 && t[1] == "atom" && t[2] == "types") {
      const auto v = parse<std::int64_t>(t[0]);
      if (!v || *v < 1 || *v > 256) r.fail(l.number, l.text, "the atom type count must be an integer in 1..256");
      h.n_types = *v;
    } else if (t.size() == 4 && t[2].size() == 3 && t[3].size() == 3 && t[2].substr(1) == "lo" &&
               t[3].substr(1) == "hi" && t[2][0] == t[3][0] && t[2][0] >= 'x' && t[2][0] <= 'z') {
      const auto lo = parse<double>(t[0]), hi = parse<double>(t[1]);
      if (!lo || !hi || !(*lo < *hi)) r.fail(l.number, l.text, "box bounds must be two numbers with lo < hi");
      box[t[2][0] - 'x'] = std::pair{*lo, *hi};
    } else if (t.size() == 6 && t[3] == "xy") {
      r.fail(l.number, l.text, "triclinic boxes are not supported");
    } else {
      r.fail(l.number, l.text, "a header line must be \"N atoms\", \"N atom types\" or \"lo hi xlo xhi\" (or y, z)");
    }
  }
  if (!n_atoms) r.fail("(no \"N atoms\" line)", "the header must give the atom count");
  for (int d = 0; d < 3; ++d) {
    if (!box[d]) {
      const char axis = static_cast<char>('x' + d);
      r.fail(std::string("(no \"") + axis + "lo " + axis + "hi\" line)", "the header must give the box along x, y and z");
    }
    h.box[d] = *box[d];
  }
  h.n_atoms = *n_atoms;
  return h;
}

struct Atom {
  std::int64_t id;
  GrainInit grain;
  std::array<int, 3> image;
};
using Velocity = std::pair<std::int64_t, std::pair<Vec3, Vec3>>;

Atom atom_line(const Reader& r, const Line& l, const std::vector<std::string_view>& t, std::int64_t id, std::int64_t n_types) {
  if (t.size() != 7 && t.size() != 10) r.fail(l.number, l.text, "an Atoms line must be: id type diameter density x y z [ix iy iz]");
  double v[5];
  for (int c = 0; c < 5; ++c) {
    const auto value = parse<double>(t[2 + c]);
    if (!value) r.fail(l.number, l.text, "diameter, density and x y z must be finite numbers");
    v[c] = *value;
  }
  std::array<int, 3> image{0, 0, 0};
  for (std::size_t c = 7; c < t.size(); ++c) {
    const auto flag = parse<int>(t[c]);
    if (!flag) r.fail(l.number, l.text, "image flags must be integers");
    image[c - 7] = *flag;
  }
  const auto type = parse<std::int64_t>(t[1]);
  if (!type || *type < 1 || *type > (n_types > 0 ? n_types : 256)) {
    r.fail(l.number, l.text, "the atom type must be an integer in 1.." + std::to_string(n_types > 0 ? n_types : 256));
  }
  if (!(v[0] > 0.0) || !(v[1] > 0.0)) r.fail(l.number, l.text, "diameter and density must be positive");
  GrainInit g;
  g.radius = 0.5 * v[0];
  g.density = v[1];
  g.position = {v[2], v[3], v[4]};
  g.material = static_cast<std::uint8_t>(*type - 1);
  return {id, g, image};
}

Velocity velocity_line(const Reader& r, const Line& l, const std::vector<std::string_view>& t, std::int64_t id) {
  if (t.size() != 7) r.fail(l.number, l.text, "a Velocities line must be: id vx vy vz wx wy wz");
  double v[6];
  for (int c = 0; c < 6; ++c) {
    const auto value = parse<double>(t[1 + c]);
    if (!value) r.fail(l.number, l.text, "velocities must be finite numbers");
    v[c] = *value;
  }
  return {id, {{v[0], v[1], v[2]}, {v[3], v[4], v[5]}}};
}

// Sections from line k: a name line, then body lines up to the next name.
void read_sections(const Reader& r, const std::vector<Line>& lines, std::size_t k, const Header& h, std::vector<Atom>& atoms,
                   std::vector<Velocity>& velocities) {
  bool seen_atoms = false, seen_velocities = false;
  while (k < lines.size()) {
    const Line& head = lines[k++];
    if (head.content.empty()) continue;
    const bool is_atoms = head.content == "Atoms", is_velocities = head.content == "Velocities";
    if ((is_atoms && seen_atoms) || (is_velocities && seen_velocities)) r.fail(head.number, head.text, "each section may appear only once");
    if (is_atoms && !head.comment.empty() && head.comment != "sphere") {
      r.fail(head.number, head.text, "the Atoms section must be atom_style sphere");
    }
    seen_atoms |= is_atoms;
    seen_velocities |= is_velocities;
    for (; k < lines.size(); ++k) {
      const Line& l = lines[k];
      if (l.content.empty()) continue;
      if (!starts_with_number(l.content)) break;
      if (!is_atoms && !is_velocities) continue;
      const auto t = split(l.content);
      const auto id = parse<std::int64_t>(t[0]);
      if (!id || *id < 1) r.fail(l.number, l.text, "an atom id must be a positive integer");
      if (is_atoms) atoms.push_back(atom_line(r, l, t, *id, h.n_types));
      else velocities.push_back(velocity_line(r, l, t, *id));
    }
    const std::size_t count = is_atoms ? atoms.size() : velocities.size();
    if ((is_atoms || is_velocities) && count != static_cast<std::size_t>(h.n_atoms)) {
      r.fail(head.number, head.text,
             "the section lists " + std::to_string(count) + " atoms but the header declares " + std::to_string(h.n_atoms) + " atoms");
    }
  }
  if (h.n_atoms > 0 && !seen_atoms) r.fail("(no Atoms section)", "the file must have an \"Atoms # sphere\" section");
}

// Atoms sorted by id, each given its velocity line.
void attach_velocities(const Reader& r, std::vector<Atom>& atoms, const std::vector<Velocity>& velocities) {
  std::sort(atoms.begin(), atoms.end(), [](const Atom& a, const Atom& b) { return a.id < b.id; });
  for (std::size_t i = 1; i < atoms.size(); ++i) {
    if (atoms[i].id == atoms[i - 1].id) r.fail("atom id " + std::to_string(atoms[i].id), "atom ids must be unique");
  }
  std::vector<bool> has_velocity(atoms.size(), false);
  for (const auto& [id, vw] : velocities) {
    const auto it = std::lower_bound(atoms.begin(), atoms.end(), id, [](const Atom& a, std::int64_t key) { return a.id < key; });
    if (it == atoms.end() || it->id != id) {
      r.fail("Velocities: atom id " + std::to_string(id), "every velocity must belong to an atom in the Atoms section");
    }
    const std::size_t i = static_cast<std::size_t>(it - atoms.begin());
    if (has_velocity[i]) r.fail("Velocities: atom id " + std::to_string(id), "each atom may have one velocity line");
    has_velocity[i] = true;
    it->grain.velocity = vw.first;
    it->grain.angular_velocity = vw.second;
  }
}

}  // namespace

LammpsBed read_lammps_data(const std::string& path) {
  const Reader r(path);
  std::ifstream in(path, std::ios::binary);
  if (!in) r.fail("(unreadable)", "cannot open the LAMMPS data file");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::vector<Line> lines = split_lines(text);
  std::size_t k = 1;
  const Header h = read_header(r, lines, k);
  LammpsBed bed;
  bed.domain.lo = {h.box[0].first, h.box[1].first, h.box[2].first};
  bed.domain.hi = {h.box[0].second, h.box[1].second, h.box[2].second};
  std::vector<Atom> atoms;
  std::vector<Velocity> velocities;
  read_sections(r, lines, k, h, atoms, velocities);
  attach_velocities(r, atoms, velocities);
  bed.grains.reserve(atoms.size());
  bed.image.reserve(atoms.size());
  for (const Atom& a : atoms) {
    bed.grains.push_back(a.grain);
    bed.image.push_back(a.image);
  }
  return bed;
}

LammpsBed replicate(const LammpsBed& bed, int nx, int ny) {
  if (nx < 1 || ny < 1) {
    throw InputError("replicate", std::to_string(nx) + " x " + std::to_string(ny), "both factors must be at least 1");
  }
  const Vec3 l = bed.domain.length();
  LammpsBed out;
  out.domain = bed.domain;
  out.domain.hi.x = bed.domain.lo.x + nx * l.x;
  out.domain.hi.y = bed.domain.lo.y + ny * l.y;
  const Vec3 big = out.domain.length();
  const std::size_t n = bed.grains.size() * static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny);
  out.grains.reserve(n);
  out.image.reserve(n);
  // Wraps an unwrapped coordinate into [lo, lo + length), counting the images crossed.
  auto wrap = [](double u, double lo, double length, int& image) {
    image = static_cast<int>(std::floor((u - lo) / length));
    return u - image * length;
  };
  for (int iy = 0; iy < ny; ++iy) {
    for (int ix = 0; ix < nx; ++ix) {
      for (std::size_t k = 0; k < bed.grains.size(); ++k) {
        GrainInit g = bed.grains[k];
        std::array<int, 3> image = k < bed.image.size() ? bed.image[k] : std::array<int, 3>{0, 0, 0};
        g.position.x = wrap(g.position.x + (ix + image[0]) * l.x, out.domain.lo.x, big.x, image[0]);
        g.position.y = wrap(g.position.y + (iy + image[1]) * l.y, out.domain.lo.y, big.y, image[1]);
        out.grains.push_back(g);
        out.image.push_back(image);
      }
    }
  }
  return out;
}

std::string lammps_data_text(const Particles& g, const Domain& d) {
  std::vector<std::size_t> order(g.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return g.id[a] < g.id[b]; });
  std::string out = fmt::format("LAMMPS data file written by intrude export-lammps\n\n{} atoms\n1 atom types\n\n", g.size());
  out += fmt::format("{:.17g} {:.17g} xlo xhi\n{:.17g} {:.17g} ylo yhi\n{:.17g} {:.17g} zlo zhi\n\nAtoms # sphere\n\n", d.lo.x, d.hi.x,
                     d.lo.y, d.hi.y, d.lo.z, d.hi.z);
  for (std::size_t k = 0; k < order.size(); ++k) {
    const std::size_t i = order[k];
    const double volume = 4.0 / 3.0 * M_PI * g.radius[i] * g.radius[i] * g.radius[i];
    out += fmt::format("{} 1 {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} 0 0 0\n", k + 1, 2.0 * g.radius[i], g.mass[i] / volume, g.x[i],
                       g.y[i], g.z[i]);
  }
  out += "\nVelocities\n\n";
  for (std::size_t k = 0; k < order.size(); ++k) {
    const std::size_t i = order[k];
    out += fmt::format("{} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g}\n", k + 1, g.motion[i].vx, g.motion[i].vy, g.motion[i].vz, g.motion[i].wx, g.motion[i].wy, g.motion[i].wz);
  }
  return out;
}

}  // namespace intrude
