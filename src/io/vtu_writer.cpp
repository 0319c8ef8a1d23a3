#include "io/vtu_writer.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <exception>

namespace intrude {

namespace {

std::string time_field(std::optional<double> time_s) {
  if (!time_s) return "";
  return fmt::format("<FieldData>\n<DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" format=\"ascii\">\n{:.17g}\n"
                     "</DataArray>\n</FieldData>\n", *time_s);
}

}  // namespace

std::string grains_vtu(const Particles& p, std::optional<double> time_s) {
  const std::size_t n = p.size();
  std::string out;
  out.reserve(n * 160 + 1024);
  out += "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">\n";
  out += "<UnstructuredGrid>\n" + time_field(time_s);
  out += fmt::format("<Piece NumberOfPoints=\"{}\" NumberOfCells=\"{}\">\n", n, n);
  out += "<Points>\n<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i) out += fmt::format("{:.9g} {:.9g} {:.9g}\n", p.x[i], p.y[i], p.z[i]);
  out += "</DataArray>\n</Points>\n<PointData Scalars=\"radius\" Vectors=\"velocity\">\n";
  out += "<DataArray type=\"UInt32\" Name=\"id\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i) out += fmt::format("{}\n", p.id[i]);
  out += "</DataArray>\n<DataArray type=\"Float64\" Name=\"radius\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i) out += fmt::format("{:.9g}\n", p.radius[i]);
  out += "</DataArray>\n<DataArray type=\"Float64\" Name=\"velocity\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i) out += fmt::format("{:.9g} {:.9g} {:.9g}\n", p.motion[i].vx, p.motion[i].vy, p.motion[i].vz);
  out += "</DataArray>\n<DataArray type=\"Float64\" Name=\"speed\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i) out += fmt::format("{:.9g}\n", std::sqrt(p.motion[i].vx * p.motion[i].vx + p.motion[i].vy * p.motion[i].vy + p.motion[i].vz * p.motion[i].vz));
  out += "</DataArray>\n</PointData>\n<Cells>\n<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i) out += fmt::format("{}\n", i);
  out += "</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i) out += fmt::format("{}\n", i + 1);
  out += "</DataArray>\n<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i) out += "1\n";
  out += "</DataArray>\n</Cells>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n";
  return out;
}

std::string surface_vtu(const SurfaceMesh& mesh, std::optional<double> time_s) {
  std::string out = "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">\n";
  out += "<UnstructuredGrid>\n" + time_field(time_s);
  out += fmt::format("<Piece NumberOfPoints=\"{}\" NumberOfCells=\"{}\">\n", mesh.points.size(), mesh.triangles.size());
  out += "<Points>\n<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (const Vec3& q : mesh.points) out += fmt::format("{:.9g} {:.9g} {:.9g}\n", q.x, q.y, q.z);
  out += "</DataArray>\n</Points>\n<Cells>\n<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
  for (const auto& t : mesh.triangles) out += fmt::format("{} {} {}\n", t[0], t[1], t[2]);
  out += "</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
  for (std::size_t k = 0; k < mesh.triangles.size(); ++k) out += fmt::format("{}\n", 3 * (k + 1));
  out += "</DataArray>\n<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n";
  for (std::size_t k = 0; k < mesh.triangles.size(); ++k) out += "5\n";  // VTK_TRIANGLE
  out += "</DataArray>\n</Cells>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n";
  return out;
}

std::string pvd_collection(std::vector<std::pair<double, std::string>> datasets) {
  std::sort(datasets.begin(), datasets.end());
  std::string out = "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n<Collection>\n";
  for (const auto& [t, file] : datasets) out += fmt::format("<DataSet timestep=\"{:.17g}\" group=\"\" part=\"0\" file=\"{}\"/>\n", t, file);
  out += "</Collection>\n</VTKFile>\n";
  return out;
}

std::optional<double> vtu_time_value(const std::string& text) {
  const std::string tag = "Name=\"TimeValue\"";
  const auto at = text.find(tag);
  if (at == std::string::npos) return std::nullopt;
  const auto start = text.find('>', at);
  if (start == std::string::npos) return std::nullopt;
  try {
    return std::stod(text.substr(start + 1, 40));
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

}  // namespace intrude
