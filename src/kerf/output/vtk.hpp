#pragma once
// VTK XML output that ParaView opens: PolyData (.vtp) pieces and a .pvd time series.
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "kerf/geom/convex_polyhedron.hpp"

namespace kerf::output {

/// Collects polygons (and polylines) with per-cell data, then writes one .vtp file.
/// Cell fields are per polygon; helpers add a value for every face of a polyhedron.
class PolyDataBuilder {
 public:
  /// Adds every face of `shape` placed at `pose`, positions scaled by `lengthScale`
  /// (e.g. 1e6 to write micrometres). Returns the number of polygons added.
  int addPolyhedron(const geom::ConvexPolyhedron& shape, const Pose& pose,
                    double lengthScale = 1.0);
  /// Adds one open polyline as a VTK line cell.
  void addPolyline(const std::vector<Vec3>& points, double lengthScale = 1.0);
  /// Appends `count` copies of a scalar / 3-vector to the named cell field (created on
  /// first use). Every field must end with one value per cell (polygons then lines).
  void addCellScalar(const std::string& name, double value, int count = 1);
  void addCellVector(const std::string& name, const Vec3& value, int count = 1);
  std::size_t polygonCount() const;
  std::size_t lineCount() const;
  /// Writes ASCII VTK XML PolyData; throws std::runtime_error on I/O failure or when a
  /// field has the wrong number of values.
  void write(const std::filesystem::path& file) const;

 private:
  struct Field {
    std::string name;
    int components;
    std::vector<double> values;
  };
  Field& field(const std::string& name, int components);
  std::vector<Vec3> points_;
  std::vector<std::vector<int>> polys_;
  std::vector<std::vector<int>> lines_;
  std::vector<Field> fields_;
};

/// Writes a ParaView collection: (time, file relative to the .pvd) per entry.
void writePvd(const std::filesystem::path& file,
              const std::vector<std::pair<double, std::string>>& entries);

}  // namespace kerf::output
