#include "kerf/output/vtk.hpp"

#include <stdexcept>

#include "kerf/output/table.hpp"

namespace kerf::output {

namespace {

std::string xmlEscape(std::string_view s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&apos;";
        break;
      default:
        out.push_back(c);
    }
  }
  return out;
}

// Connectivity and offsets of a cell list (offsets are end positions, VTK XML 0.1).
void appendCells(std::string& out, const char* tag, const std::vector<std::vector<int>>& cells) {
  if (cells.empty()) return;
  out += "      <";
  out += tag;
  out += ">\n        <DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
  for (const auto& cell : cells) {
    out += "         ";
    for (int id : cell) {
      out.push_back(' ');
      out += std::to_string(id);
    }
    out.push_back('\n');
  }
  out +=
      "        </DataArray>\n        <DataArray type=\"Int64\" Name=\"offsets\" "
      "format=\"ascii\">\n";
  long long end = 0;
  std::size_t inLine = 0;
  for (const auto& cell : cells) {
    end += static_cast<long long>(cell.size());
    out += inLine == 0 ? "          " : " ";
    out += std::to_string(end);
    if (++inLine == 16) {
      out.push_back('\n');
      inLine = 0;
    }
  }
  if (inLine) out.push_back('\n');
  out += "        </DataArray>\n      </";
  out += tag;
  out += ">\n";
}

}  // namespace

int PolyDataBuilder::addPolyhedron(const geom::ConvexPolyhedron& shape, const Pose& pose,
                                   double lengthScale) {
  const int base = static_cast<int>(points_.size());
  for (const Vec3& v : shape.vertices()) points_.push_back(lengthScale * pose.toWorld(v));
  for (const geom::Face& face : shape.faces()) {
    std::vector<int> poly;
    poly.reserve(face.loop.size());
    for (int i : face.loop) poly.push_back(base + i);  // loops are CCW from outside: VTK's order
    polys_.push_back(std::move(poly));
  }
  return static_cast<int>(shape.faces().size());
}

void PolyDataBuilder::addPolyline(const std::vector<Vec3>& points, double lengthScale) {
  std::vector<int> line;
  line.reserve(points.size());
  for (const Vec3& p : points) {
    line.push_back(static_cast<int>(points_.size()));
    points_.push_back(lengthScale * p);
  }
  lines_.push_back(std::move(line));
}

PolyDataBuilder::Field& PolyDataBuilder::field(const std::string& name, int components) {
  for (Field& f : fields_) {
    if (f.name == name) {
      if (f.components != components) {
        throw std::runtime_error("VTK cell field '" + name + "' has " +
                                 std::to_string(f.components) + " components, not " +
                                 std::to_string(components));
      }
      return f;
    }
  }
  fields_.push_back(Field{name, components, {}});
  return fields_.back();
}

void PolyDataBuilder::addCellScalar(const std::string& name, double value, int count) {
  Field& f = field(name, 1);
  f.values.insert(f.values.end(), static_cast<std::size_t>(count), value);
}

void PolyDataBuilder::addCellVector(const std::string& name, const Vec3& value, int count) {
  Field& f = field(name, 3);
  for (int i = 0; i < count; ++i)
    f.values.insert(f.values.end(), {value.x(), value.y(), value.z()});
}

std::size_t PolyDataBuilder::polygonCount() const {
  return polys_.size();
}
std::size_t PolyDataBuilder::lineCount() const {
  return lines_.size();
}

void PolyDataBuilder::write(const std::filesystem::path& file) const {
  const std::size_t nPoly = polys_.size();
  const std::size_t nLine = lines_.size();
  const std::size_t nCell = nPoly + nLine;
  for (const Field& f : fields_) {
    const std::size_t expected = nCell * static_cast<std::size_t>(f.components);
    if (f.values.size() != expected) {
      throw std::runtime_error("VTK file '" + file.string() + "': cell field '" + f.name +
                               "' has " + std::to_string(f.values.size()) + " values, expected " +
                               std::to_string(expected) + " (" + std::to_string(nPoly) +
                               " polygons + " + std::to_string(nLine) + " lines, " +
                               std::to_string(f.components) + " components)");
    }
  }

  std::string out;
  out.reserve(64 * points_.size() + 16 * nCell * (1 + fields_.size()) + 1024);
  out += "<?xml version=\"1.0\"?>\n";
  out += "<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\">\n";
  out += "  <PolyData>\n";
  out += "    <Piece NumberOfPoints=\"" + std::to_string(points_.size()) +
         "\" NumberOfVerts=\"0\" NumberOfLines=\"" + std::to_string(nLine) +
         "\" NumberOfStrips=\"0\" NumberOfPolys=\"" + std::to_string(nPoly) + "\">\n";

  if (!fields_.empty()) {
    out += "      <CellData>\n";
    for (const Field& f : fields_) {
      out += "        <DataArray type=\"Float64\" Name=\"" + xmlEscape(f.name) +
             "\" NumberOfComponents=\"" + std::to_string(f.components) + "\" format=\"ascii\">\n";
      // The builder stores polygons first, then lines; VTK numbers cells verts, lines,
      // polys, strips, so the line values come first in the file.
      const std::size_t k = static_cast<std::size_t>(f.components);
      auto emit = [&](std::size_t cell) {
        out += "         ";
        for (std::size_t c = 0; c < k; ++c) {
          out.push_back(' ');
          appendDouble(out, f.values[cell * k + c]);
        }
        out.push_back('\n');
      };
      for (std::size_t i = 0; i < nLine; ++i) emit(nPoly + i);
      for (std::size_t i = 0; i < nPoly; ++i) emit(i);
      out += "        </DataArray>\n";
    }
    out += "      </CellData>\n";
  }

  out += "      <Points>\n";
  out +=
      "        <DataArray type=\"Float64\" Name=\"Points\" NumberOfComponents=\"3\" "
      "format=\"ascii\">\n";
  for (const Vec3& p : points_) {
    out += "          ";
    appendDouble(out, p.x());
    out.push_back(' ');
    appendDouble(out, p.y());
    out.push_back(' ');
    appendDouble(out, p.z());
    out.push_back('\n');
  }
  out += "        </DataArray>\n      </Points>\n";
  appendCells(out, "Lines", lines_);
  appendCells(out, "Polys", polys_);
  out += "    </Piece>\n  </PolyData>\n</VTKFile>\n";
  platform::writeFileAtomic(file, out);
}

void writePvd(const std::filesystem::path& file,
              const std::vector<std::pair<double, std::string>>& entries) {
  std::string out;
  out += "<?xml version=\"1.0\"?>\n";
  out += "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n";
  out += "  <Collection>\n";
  for (const auto& [time, name] : entries) {
    out += "    <DataSet timestep=\"";
    appendDouble(out, time);
    out += "\" group=\"\" part=\"0\" file=\"" + xmlEscape(name) + "\"/>\n";
  }
  out += "  </Collection>\n</VTKFile>\n";
  platform::writeFileAtomic(file, out);
}

}  // namespace kerf::output
