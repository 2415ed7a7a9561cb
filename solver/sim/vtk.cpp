#include "solver/sim/vtk.hpp"

#include <charconv>
#include <fstream>
#include <stdexcept>
#include <string_view>

namespace forgetwin::sim {
namespace {

// Shortest text that reads back to the same double, locale-independent ("C" digits always).
void Append(std::string& out, double v) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, v);
  out.append(buffer, result.ptr);
}

// One <DataArray> of doubles, `per_line` values to a line.
void DataArray(std::string& out, std::string_view name, int components,
               const std::vector<double>& values, std::size_t per_line) {
  out += "        <DataArray type=\"Float64\" Name=\"";
  out += name;
  out += "\" NumberOfComponents=\"" + std::to_string(components) + "\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < values.size(); ++i) {
    out += (i % per_line == 0) ? "          " : " ";
    Append(out, values[i]);
    if (i % per_line == per_line - 1 || i + 1 == values.size()) out += "\n";
  }
  out += "        </DataArray>\n";
}

// An integer <DataArray> 0, 1, ... or a constant, for the cells.
void IntArray(std::string& out, std::string_view type, std::string_view name, std::size_t n,
              std::size_t first, std::size_t step) {
  out += "        <DataArray type=\"";
  out += type;
  out += "\" Name=\"";
  out += name;
  out += "\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i) {
    out += (i % 16 == 0) ? "          " : " ";
    out += std::to_string(first + i * step);
    if (i % 16 == 15 || i + 1 == n) out += "\n";
  }
  out += "        </DataArray>\n";
}

void WriteText(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  out.close();
  if (!out) throw std::runtime_error(path.string() + ": cannot write the file");
}

}  // namespace

void WriteVtu(const std::filesystem::path& path, const std::vector<std::array<double, 3>>& points,
              const std::vector<PointField>& fields) {
  const std::size_t n = points.size();
  for (const PointField& f : fields) {
    if ((f.components != 1 && f.components != 3) ||
        f.values.size() != n * static_cast<std::size_t>(f.components)) {
      throw std::runtime_error("WriteVtu: field '" + f.name + "' has " +
                               std::to_string(f.values.size()) + " values for " +
                               std::to_string(n) + " points x " + std::to_string(f.components) +
                               " components");
    }
  }
  std::string out;
  out += "<?xml version=\"1.0\"?>\n";
  out += "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\">\n";
  out += "  <UnstructuredGrid>\n";
  out += "    <Piece NumberOfPoints=\"" + std::to_string(n) + "\" NumberOfCells=\"" +
         std::to_string(n) + "\">\n";
  out += "      <PointData>\n";
  for (const PointField& f : fields)
    DataArray(out, f.name, f.components, f.values, 9);
  out += "      </PointData>\n";
  out += "      <Points>\n";
  std::vector<double> xyz;
  xyz.reserve(3 * n);
  for (const auto& p : points)
    xyz.insert(xyz.end(), p.begin(), p.end());
  DataArray(out, "Points", 3, xyz, 9);
  out += "      </Points>\n";
  // One VTK_VERTEX (type 1) cell per point.
  out += "      <Cells>\n";
  IntArray(out, "Int64", "connectivity", n, 0, 1);
  IntArray(out, "Int64", "offsets", n, 1, 1);
  IntArray(out, "UInt8", "types", n, 1, 0);
  out += "      </Cells>\n";
  out += "    </Piece>\n";
  out += "  </UnstructuredGrid>\n";
  out += "</VTKFile>\n";
  WriteText(path, out);
}

void PvdCollection::Add(double time_s, const std::string& relative_file) {
  entries_.push_back({time_s, relative_file});
}

void PvdCollection::Write(const std::filesystem::path& path) const {
  std::string out;
  out += "<?xml version=\"1.0\"?>\n";
  out += "<VTKFile type=\"Collection\" version=\"1.0\" byte_order=\"LittleEndian\">\n";
  out += "  <Collection>\n";
  for (const Entry& e : entries_) {
    out += "    <DataSet timestep=\"";
    Append(out, e.time_s);
    out += "\" group=\"\" part=\"0\" file=\"" + e.file + "\"/>\n";
  }
  out += "  </Collection>\n";
  out += "</VTKFile>\n";
  WriteText(path, out);
}

}  // namespace forgetwin::sim
