#include "io/vtu_reader.hpp"

#include <fstream>
#include <sstream>
#include <vector>

#include "core/error.hpp"

namespace intrude {

namespace {

// The numbers of the DataArray whose opening tag contains `marker`.
std::vector<double> data_array(const std::string& text, const std::string& marker, const std::string& path) {
  auto tag = text.find(marker);
  // The positions are the first DataArray inside <Points>.
  if (tag != std::string::npos && marker == "<Points>") tag = text.find("<DataArray", tag);
  if (tag == std::string::npos) throw InputError(path, "(no " + marker + ")", "must be a grain snapshot written by intrude");
  const auto begin = text.find('>', tag);
  const auto end = text.find("</DataArray>", begin);
  if (begin == std::string::npos || end == std::string::npos) throw InputError(path, "(truncated)", "must be a complete .vtu file");
  std::istringstream in(text.substr(begin + 1, end - begin - 1));
  std::vector<double> values;
  double v = 0.0;
  while (in >> v) values.push_back(v);
  if (!in.eof()) throw InputError(path, "(" + marker + ")", "must hold numbers only");
  return values;
}

}  // namespace

Particles read_grains_vtu(const std::string& path, double density) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "(missing)", "the file must exist and be readable");
  std::ostringstream text;
  text << in.rdbuf();
  const std::string s = text.str();
  const std::vector<double> points = data_array(s, "<Points>", path);
  const std::vector<double> radius = data_array(s, "Name=\"radius\"", path);
  const std::vector<double> velocity = data_array(s, "Name=\"velocity\"", path);
  const std::size_t n = radius.size();
  if (points.size() != 3 * n || velocity.size() != 3 * n) {
    throw InputError(path, "(array lengths)", "positions, radii and velocities must describe the same grains");
  }
  Particles p;
  for (std::size_t i = 0; i < n; ++i) {
    GrainInit g;
    g.position = {points[3 * i], points[3 * i + 1], points[3 * i + 2]};
    g.velocity = {velocity[3 * i], velocity[3 * i + 1], velocity[3 * i + 2]};
    g.radius = radius[i];
    g.density = density;
    if (!(g.radius > 0.0)) throw InputError(path, "(radius of grain " + std::to_string(i) + ")", "must be > 0");
    p.add(g);
  }
  return p;
}

}  // namespace intrude
