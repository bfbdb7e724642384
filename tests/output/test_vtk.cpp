// VTK XML output (src/kerf/output/vtk.hpp), read back with the real VTK reader (python3-vtk9):
// a check of the text alone would pass files that ParaView refuses or misreads.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>

#include "common/temp_dir.hpp"
#include "kerf/geom/convex_polyhedron.hpp"
#include "kerf/output/table.hpp"
#include "kerf/output/vtk.hpp"
#include "kerf/platform/python_interpreter.hpp"

namespace fs = std::filesystem;
using namespace kerf;
using namespace kerf;
using namespace kerf::output;
using nlohmann::json;

namespace {

// Reads a .vtp with vtkXMLPolyDataReader and prints what a user would see in ParaView as
// JSON: counts, per-cell point ids/type/values/centre, field names and components, and
// each polyhedron's edge use (a closed surface uses every edge twice, in opposite
// directions when the faces are consistently oriented).
constexpr const char* kReadVtp = R"PY(
import json, sys
from vtkmodules.vtkIOXML import vtkXMLPolyDataReader
errors = []
r = vtkXMLPolyDataReader()
r.AddObserver("ErrorEvent", lambda obj, ev: errors.append(ev))
r.SetFileName(sys.argv[1])
r.Update()
pd = r.GetOutput()
cd = pd.GetCellData()
out = {"errors": len(errors), "points": pd.GetNumberOfPoints(), "polys": pd.GetNumberOfPolys(),
       "lines": pd.GetNumberOfLines(), "cells": pd.GetNumberOfCells(), "fields": {}, "cell": []}
for a in range(cd.GetNumberOfArrays()):
    arr = cd.GetArray(a)
    out["fields"][arr.GetName()] = {"components": arr.GetNumberOfComponents(),
                                    "type": arr.GetDataTypeAsString(),
                                    "tuples": arr.GetNumberOfTuples()}
pts = pd.GetPoints()
for i in range(pd.GetNumberOfCells()):
    ids = pd.GetCell(i).GetPointIds()
    pid = [ids.GetId(k) for k in range(ids.GetNumberOfIds())]
    xyz = [pts.GetPoint(p) for p in pid]
    centre = [sum(c[k] for c in xyz) / len(xyz) for k in range(3)]
    # Newell normal of the loop: its direction tells the orientation of the polygon.
    n = [0.0, 0.0, 0.0]
    for k in range(len(xyz)):
        p, q = xyz[k], xyz[(k + 1) % len(xyz)]
        n[0] += (p[1] - q[1]) * (p[2] + q[2])
        n[1] += (p[2] - q[2]) * (p[0] + q[0])
        n[2] += (p[0] - q[0]) * (p[1] + q[1])
    values = {}
    for a in range(cd.GetNumberOfArrays()):
        arr = cd.GetArray(a)
        values[arr.GetName()] = list(arr.GetTuple(i))
    out["cell"].append({"type": pd.GetCellType(i), "ids": pid, "centre": centre, "normal": n,
                        "values": values, "points": xyz})
print(json.dumps(out))
)PY";

// Parses each .pvd given as XML and opens every data set it names, relative to the .pvd.
constexpr const char* kReadPvd = R"PY(
import json, os, sys
import xml.etree.ElementTree as ET
from vtkmodules.vtkIOXML import vtkXMLPolyDataReader
out = []
for pvd in sys.argv[1:]:
    root = ET.parse(pvd).getroot()
    assert root.tag == "VTKFile" and root.get("type") == "Collection", root.attrib
    sets = []
    for ds in root.find("Collection").findall("DataSet"):
        path = os.path.join(os.path.dirname(pvd), ds.get("file"))
        errors = []
        r = vtkXMLPolyDataReader()
        r.AddObserver("ErrorEvent", lambda obj, ev: errors.append(ev))
        r.SetFileName(path)
        r.Update()
        cd = r.GetOutput().GetCellData()
        sets.append({"time": float(ds.get("timestep")), "file": ds.get("file"),
                     "exists": os.path.exists(path), "errors": len(errors),
                     "polys": r.GetOutput().GetNumberOfPolys(),
                     "fields": [cd.GetArrayName(a) for a in range(cd.GetNumberOfArrays())]})
    out.append(sets)
print(json.dumps(out))
)PY";

json runPython(const char* script, const std::vector<fs::path>& files) {
  const std::string py =
      platform::findPython({"vtkmodules.vtkIOXML"});  // throws (test fails) without python3-vtk9
  std::vector<std::string> argv = {py, "-c", script};
  for (const auto& f : files) argv.push_back(f.string());
  const platform::ProcessResult r = platform::runProcess(argv);
  EXPECT_EQ(r.exitCode, 0) << r.err;
  EXPECT_EQ(r.err.find("ERROR"), std::string::npos) << r.err;
  return json::parse(r.out);
}

class VtkTest : public ::kerf::testing::TempDirTest {
 protected:
  VtkTest() : TempDirTest("vtk") {}
};

geom::ConvexPolyhedron tetrahedron() {
  // Corners (0,0,0), (1,0,0), (0,1,0), (0,0,1): three coordinate planes and x+y+z <= 1.
  const double s = 1.0 / std::sqrt(3.0);
  const std::vector<geom::Plane> planes = {
      {Vec3(-1, 0, 0), 0.0}, {Vec3(0, -1, 0), 0.0}, {Vec3(0, 0, -1), 0.0}, {Vec3(s, s, s), s}};
  return *geom::ConvexPolyhedron::fromHalfSpaces(planes);
}

}  // namespace

TEST_F(VtkTest, CubeTetrahedronAndPolylineReadBackByVtk) {
  PolyDataBuilder b;
  // A 2 x 4 x 6 m box turned 90 degrees about z and moved to (1, 2, 3) m, written in
  // decimetres (scale 10): in the file it spans x 10*(1 +- 2), y 10*(2 +- 1), z 10*(3 +- 3).
  Pose boxPose;
  boxPose.position = Vec3(1, 2, 3);
  boxPose.rotation = Quat(Eigen::AngleAxisd(std::numbers::pi / 2, Vec3::UnitZ()));
  EXPECT_EQ(b.addPolyhedron(geom::ConvexPolyhedron::box(Vec3(1, 2, 3)), boxPose, 10.0), 6);
  b.addCellScalar("id", 1.0, 6);
  b.addCellVector("velocity_m_s", Vec3(1.0 / 3.0, -2.0, 0.0), 6);
  Pose tetPose;
  tetPose.position = Vec3(-5, 0, 0);
  EXPECT_EQ(b.addPolyhedron(tetrahedron(), tetPose), 4);
  b.addCellScalar("id", 2.0, 4);
  b.addCellVector("velocity_m_s", Vec3(0.0, 0.0, 5.0), 4);
  // The ingot profile: a polyline of 5 points.
  std::vector<Vec3> line;
  for (int k = 0; k < 5; ++k) line.emplace_back(k, k * k, 0.0);
  b.addPolyline(line);
  b.addCellScalar("id", 3.0);
  b.addCellVector("velocity_m_s", Vec3(1e-300, 6.02e23, -0.1));
  EXPECT_EQ(b.polygonCount(), 10u);
  EXPECT_EQ(b.lineCount(), 1u);
  const fs::path file = dir_ / "scene.vtp";
  b.write(file);
  EXPECT_FALSE(fs::exists(file.string() + ".tmp." + std::to_string(::getpid())));

  const json j = runPython(kReadVtp, {file});
  EXPECT_EQ(j["errors"], 0);
  EXPECT_EQ(j["points"], 8 + 4 + 5);
  EXPECT_EQ(j["polys"], 10);
  EXPECT_EQ(j["lines"], 1);
  ASSERT_EQ(j["cells"], 11);
  ASSERT_EQ(j["fields"].size(), 2u);
  EXPECT_EQ(j["fields"]["id"]["components"], 1);
  EXPECT_EQ(j["fields"]["velocity_m_s"]["components"], 3);
  EXPECT_EQ(j["fields"]["velocity_m_s"]["type"], "double");
  EXPECT_EQ(j["fields"]["id"]["tuples"], 11);

  // VTK numbers lines before polygons: cell 0 is the polyline (VTK_POLY_LINE = 4).
  const json& c0 = j["cell"][0];
  EXPECT_EQ(c0["type"], 4);
  EXPECT_EQ(c0["ids"].size(), 5u);
  EXPECT_EQ(c0["values"]["id"][0], 3.0);
  // Bit-exact doubles: Python prints the shortest repr, JSON parses it exactly.
  EXPECT_EQ(c0["values"]["velocity_m_s"][0].get<double>(), 1e-300);
  EXPECT_EQ(c0["values"]["velocity_m_s"][1].get<double>(), 6.02e23);
  EXPECT_EQ(c0["points"][3][1].get<double>(), 9.0);

  int boxFaces = 0, tetFaces = 0;
  for (std::size_t i = 1; i < 11; ++i) {
    const json& c = j["cell"][i];
    const double id = c["values"]["id"][0];
    const Vec3 centre(c["centre"][0], c["centre"][1], c["centre"][2]);
    const Vec3 normal(c["normal"][0], c["normal"][1], c["normal"][2]);
    if (id == 1.0) {
      ++boxFaces;
      EXPECT_EQ(c["ids"].size(), 4u);
      EXPECT_EQ(c["values"]["velocity_m_s"][0].get<double>(), 1.0 / 3.0);
      for (const auto& p : c["points"]) {
        // Corners land on +-half-extents exactly up to the rotation's round-off
        // (cos(pi/2) = 6e-17 times 10-30 m): 1e-12 is far below any wrong placement.
        EXPECT_NEAR(std::abs(p[0].get<double>() - 10.0), 20.0, 1e-12);
        EXPECT_NEAR(std::abs(p[1].get<double>() - 20.0), 10.0, 1e-12);
        EXPECT_NEAR(std::abs(p[2].get<double>() - 30.0), 30.0, 1e-12);
      }
      // Outward orientation: the loop normal points away from the box centre.
      EXPECT_GT(normal.dot(centre - Vec3(10, 20, 30)), 0.0) << "face " << i;
    } else if (id == 2.0) {
      ++tetFaces;
      EXPECT_EQ(c["ids"].size(), 3u);
      EXPECT_EQ(c["values"]["velocity_m_s"][2].get<double>(), 5.0);
      EXPECT_GT(normal.dot(centre - Vec3(-5 + 0.25, 0.25, 0.25)), 0.0) << "face " << i;
      EXPECT_EQ(c["type"], 5);  // VTK_TRIANGLE
    } else {
      ADD_FAILURE() << "cell " << i << " has id " << id;
    }
  }
  EXPECT_EQ(boxFaces, 6);
  EXPECT_EQ(tetFaces, 4);

  // Each polyhedron is a closed, consistently oriented surface: every directed edge
  // appears once and its reverse once.
  std::map<std::pair<int, int>, int> directed;
  for (std::size_t i = 1; i < 11; ++i) {
    const auto ids = j["cell"][i]["ids"].get<std::vector<int>>();
    for (std::size_t k = 0; k < ids.size(); ++k) ++directed[{ids[k], ids[(k + 1) % ids.size()]}];
  }
  EXPECT_EQ(directed.size(), 2u * (12 + 6));  // box 12 edges, tetrahedron 6
  for (const auto& [e, n] : directed) {
    EXPECT_EQ(n, 1);
    EXPECT_EQ(directed.count({e.second, e.first}), 1u) << e.first << "-" << e.second;
  }
}

TEST_F(VtkTest, WrongFieldSizesAreRefused) {
  PolyDataBuilder b;
  b.addPolyhedron(tetrahedron(), Pose{});
  b.addCellScalar("id", 1.0, 3);  // 3 values for 4 polygons
  try {
    b.write(dir_ / "bad.vtp");
    FAIL() << "short field accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("'id' has 3 values, expected 4"), std::string::npos)
        << e.what();
  }
  EXPECT_FALSE(fs::exists(dir_ / "bad.vtp"));
  EXPECT_THROW(b.addCellVector("id", Vec3::Zero()), std::runtime_error);  // scalar field
}

TEST_F(VtkTest, EmptyBuilderWritesAValidEmptyFile) {
  PolyDataBuilder b;
  b.write(dir_ / "empty.vtp");
  const json j = runPython(kReadVtp, {dir_ / "empty.vtp"});
  EXPECT_EQ(j["errors"], 0);
  EXPECT_EQ(j["points"], 0);
  EXPECT_EQ(j["cells"], 0);
}

TEST_F(VtkTest, PvdListsTimesAndFilesThatVtkOpens) {
  fs::create_directories(dir_ / "vtk");
  for (int k = 0; k < 3; ++k) {
    PolyDataBuilder b;
    for (int g = 0; g <= k; ++g) {
      Pose p;
      p.position = Vec3(3.0 * g, 0, 0);
      b.addPolyhedron(geom::ConvexPolyhedron::box(Vec3(1, 1, 1)), p);
    }
    b.write(dir_ / "vtk" / ("grains_" + std::to_string(k) + ".vtp"));
  }
  const std::vector<std::pair<double, std::string>> entries = {
      {0.0, "vtk/grains_0.vtp"}, {2.5e-5, "vtk/grains_1.vtp"}, {5e-5, "vtk/grains_2.vtp"}};
  writePvd(dir_ / "run.pvd", entries);
  // XML escaping of names: a field and a file with & < " in them parse back intact.
  PolyDataBuilder b;
  b.addPolyhedron(tetrahedron(), Pose{});
  b.addCellScalar("a&b<\"c\">", 7.0, 4);
  b.write(dir_ / "odd & name.vtp");
  writePvd(dir_ / "odd.pvd", {{1.0, "odd & name.vtp"}});

  const json all = runPython(kReadPvd, {dir_ / "run.pvd", dir_ / "odd.pvd"});
  ASSERT_EQ(all.size(), 2u);
  const json& j = all[0];
  ASSERT_EQ(j.size(), 3u);
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(j[k]["time"].get<double>(), entries[k].first);
    EXPECT_EQ(j[k]["file"], entries[k].second);
    EXPECT_TRUE(j[k]["exists"].get<bool>());
    EXPECT_EQ(j[k]["errors"], 0);
    EXPECT_EQ(j[k]["polys"], 6 * (k + 1));
  }
  const json& jo = all[1];
  ASSERT_EQ(jo.size(), 1u);
  EXPECT_EQ(jo[0]["file"], "odd & name.vtp");
  EXPECT_TRUE(jo[0]["exists"].get<bool>());
  EXPECT_EQ(jo[0]["polys"], 4);
  EXPECT_EQ(jo[0]["fields"], json::array({"a&b<\"c\">"})) << jo[0]["fields"].dump();
}
