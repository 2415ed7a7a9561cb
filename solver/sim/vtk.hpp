// VTK XML output that ParaView opens: particle snapshots as an UnstructuredGrid of vertex cells
// (.vtu, ASCII) and a .pvd collection that lists them as a time series.
// Format: https://docs.vtk.org/en/latest/design_documents/VTKFileFormats.html (XML formats).
#pragma once

#include <array>
#include <filesystem>
#include <string>
#include <vector>

namespace forgetwin::sim {

// One point-data array: `components` values per point (1 for a scalar, 3 for a vector).
struct PointField {
  std::string name;            // carries the unit, e.g. "velocity_m_per_s"
  int components = 1;          // 1 or 3
  std::vector<double> values;  // point-major, size = components x number of points
};

// Writes `points` [m] as one VTK_VERTEX cell each, with `fields` as point data. Throws
// std::runtime_error when a field's size does not match or the file cannot be written.
void WriteVtu(const std::filesystem::path& path, const std::vector<std::array<double, 3>>& points,
              const std::vector<PointField>& fields);

// A .pvd time series: Add() a snapshot, then Write() the whole collection (rewritten each time so
// that the file on disk is complete even if the run stops early).
class PvdCollection {
 public:
  void Add(double time_s, const std::string& relative_file);
  void Write(const std::filesystem::path& path) const;
  std::size_t size() const { return entries_.size(); }

 private:
  struct Entry {
    double time_s;
    std::string file;  // relative to the .pvd
  };
  std::vector<Entry> entries_;
};

}  // namespace forgetwin::sim
