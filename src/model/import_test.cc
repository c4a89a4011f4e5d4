#include "model/import.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>

#include "geometry/error.h"
#include "model/test_support.h"

namespace mv {
namespace {

namespace fs = std::filesystem;
using V3 = Eigen::Vector3d;

// A fresh directory per test, removed afterwards.
class ImportTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("mv_model_" + std::to_string(::getpid()) + "_" + info->test_suite_name() + "_" + info->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string write(const std::string& name, const std::string& contents) const {
    const fs::path p = dir_ / name;
    std::ofstream(p, std::ios::binary) << contents;
    return p.string();
  }

  fs::path dir_;
};

test::Soup cube(double size) { return test::box_soup(V3(0, 0, 0), V3(size, size, size)); }

std::string obj_text(const test::Soup& s) {
  std::ostringstream o;
  for (const auto& p : s.positions) o << "v " << p.x() << " " << p.y() << " " << p.z() << "\n";
  for (const auto& t : s.triangles) o << "f " << t[0] + 1 << " " << t[1] + 1 << " " << t[2] + 1 << "\n";
  return o.str();
}

void expect_unit_cube_brep(const Model& m, double size) {
  EXPECT_EQ(m.vertices.size(), 8u);
  EXPECT_EQ(m.faces.size(), 6u);
  EXPECT_EQ(m.edges.size(), 12u);
  EXPECT_TRUE(m.size().isApprox(V3::Constant(size), 1e-6)) << m.size().transpose();
  EXPECT_NEAR(test::signed_volume(m.vertices, test::all_triangles(m)), size * size * size, 1e-6) << "outward";
}

TEST_F(ImportTest, ObjCubeWithPerFaceNormalsAndMaterials) {
  // Per-face normals make assimp split every corner three ways; welding rejoins them.
  const test::Soup s = cube(1.0);
  std::ostringstream o;
  o << "mtllib cube.mtl\n";
  for (const auto& p : s.positions) o << "v " << p.x() << " " << p.y() << " " << p.z() << "\n";
  for (const auto& t : s.triangles) {
    const V3 n = (s.positions[t[1]] - s.positions[t[0]]).cross(s.positions[t[2]] - s.positions[t[0]]).normalized();
    o << "vn " << n.x() << " " << n.y() << " " << n.z() << "\n";
  }
  for (std::size_t i = 0; i < s.triangles.size(); ++i) {
    if (i == 0) o << "usemtl olive\n";
    if (i == 6) o << "usemtl sand\n";
    const auto& t = s.triangles[i];
    o << "f " << t[0] + 1 << "//" << i + 1 << " " << t[1] + 1 << "//" << i + 1 << " " << t[2] + 1 << "//" << i + 1 << "\n";
  }
  write("cube.mtl", "newmtl olive\nKd 0.2 0.3 0.1\nnewmtl sand\nKd 0.7 0.6 0.4\n");
  ImportReport r;
  const Model m = import_model(write("cube.obj", o.str()), {}, &r);
  expect_unit_cube_brep(m, 1.0);
  EXPECT_EQ(m.name, "cube");
  EXPECT_EQ(r.source_triangles, 12u);
  EXPECT_EQ(r.merged_faces, 6u);
  EXPECT_EQ(r.edges, 12u);
  ASSERT_EQ(m.surfaces.size(), 2u);
  std::map<std::string, V3> albedo;
  for (const auto& s2 : m.surfaces) albedo[s2.name] = s2.material.albedo;
  ASSERT_TRUE(albedo.count("olive") && albedo.count("sand"));
  EXPECT_TRUE(albedo["olive"].isApprox(V3(0.2, 0.3, 0.1), 1e-6));
  EXPECT_TRUE(albedo["sand"].isApprox(V3(0.7, 0.6, 0.4), 1e-6));
  int faces_of[2] = {0, 0};
  for (const Face& f : m.faces) ++faces_of[f.surface];
  EXPECT_EQ(faces_of[0], 3);
  EXPECT_EQ(faces_of[1], 3);
}

TEST_F(ImportTest, PlyCubeWithQuads) {
  std::ostringstream o;
  const test::Soup s = cube(2.0);
  o << "ply\nformat ascii 1.0\nelement vertex 8\nproperty float x\nproperty float y\nproperty float z\n"
       "element face 6\nproperty list uchar int vertex_indices\nend_header\n";
  for (const auto& p : s.positions) o << p.x() << " " << p.y() << " " << p.z() << "\n";
  // Quads from the fixture's triangle pairs (t0 = a b c, t1 = a c d).
  for (std::size_t i = 0; i < 12; i += 2)
    o << "4 " << s.triangles[i][0] << " " << s.triangles[i][1] << " " << s.triangles[i][2] << " "
      << s.triangles[i + 1][2] << "\n";
  expect_unit_cube_brep(import_model(write("cube.ply", o.str())), 2.0);
}

TEST_F(ImportTest, StlCube) {
  // STL stores every triangle with its own three corners.
  const test::Soup s = cube(1.0);
  std::ostringstream o;
  o << "solid cube\n";
  for (const auto& t : s.triangles) {
    o << " facet normal 0 0 0\n  outer loop\n";
    for (int k = 0; k < 3; ++k) o << "   vertex " << s.positions[t[k]].x() << " " << s.positions[t[k]].y() << " " << s.positions[t[k]].z() << "\n";
    o << "  endloop\n endfacet\n";
  }
  o << "endsolid cube\n";
  expect_unit_cube_brep(import_model(write("cube.stl", o.str())), 1.0);
}

TEST_F(ImportTest, OffCube) {
  const test::Soup s = cube(1.0);
  std::ostringstream o;
  o << "OFF\n8 12 0\n";
  for (const auto& p : s.positions) o << p.x() << " " << p.y() << " " << p.z() << "\n";
  for (const auto& t : s.triangles) o << "3 " << t[0] << " " << t[1] << " " << t[2] << "\n";
  expect_unit_cube_brep(import_model(write("cube.off", o.str())), 1.0);
}

TEST_F(ImportTest, GltfCubeAppliesMirroringNodeTransform) {
  // Binary buffer: 8 float32 xyz positions, then 36 uint16 indices.
  const test::Soup s = cube(1.0);
  std::string bin;
  for (const auto& p : s.positions)
    for (int i = 0; i < 3; ++i) {
      const float f = static_cast<float>(p[i]);
      bin.append(reinterpret_cast<const char*>(&f), 4);
    }
  for (const auto& t : s.triangles)
    for (int v : t) {
      const std::uint16_t i = static_cast<std::uint16_t>(v);
      bin.append(reinterpret_cast<const char*>(&i), 2);
    }
  write("cube.bin", bin);
  const std::string gltf = R"({
  "asset": {"version": "2.0"},
  "scene": 0, "scenes": [{"nodes": [0]}],
  "nodes": [{"mesh": 0, "scale": [-3, 1, 1], "translation": [10, 0, 0]}],
  "meshes": [{"name": "box", "primitives": [{"attributes": {"POSITION": 0}, "indices": 1, "mode": 4}]}],
  "buffers": [{"uri": "cube.bin", "byteLength": 168}],
  "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 96, "target": 34962},
                  {"buffer": 0, "byteOffset": 96, "byteLength": 72, "target": 34963}],
  "accessors": [{"bufferView": 0, "componentType": 5126, "count": 8, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 1]},
                {"bufferView": 1, "componentType": 5123, "count": 36, "type": "SCALAR"}]
})";
  const Model m = import_model(write("cube.gltf", gltf));
  EXPECT_EQ(m.vertices.size(), 8u);
  EXPECT_EQ(m.faces.size(), 6u);
  EXPECT_EQ(m.edges.size(), 12u);
  EXPECT_TRUE(m.size().isApprox(V3(3, 1, 1), 1e-6)) << m.size().transpose();  // node scale applied
  ASSERT_EQ(m.surfaces.size(), 1u);
  EXPECT_EQ(m.surfaces[0].name, "box");  // unnamed material: named after the mesh
  // The mirroring scale flips winding; the import re-winds so triangles face outward.
  EXPECT_NEAR(test::signed_volume(m.vertices, test::all_triangles(m)), 3.0, 1e-6);
}

// A box 4 x 2 x 1 along source x, y, z with a marker block in its +x, +y, +z corner.
std::string box_with_marker_obj(double scale = 1.0) {
  test::Soup s = test::box_soup(V3(0, 0, 0), scale * V3(4, 2, 1));
  const test::Soup marker = test::box_soup(scale * V3(3.5, 1.5, 0.5), scale * V3(4, 2, 1));
  for (const auto& t : marker.triangles) s.triangles.push_back({t[0] + 8, t[1] + 8, t[2] + 8});
  s.positions.insert(s.positions.end(), marker.positions.begin(), marker.positions.end());
  return obj_text(s);
}

bool has_vertex(const Model& m, const V3& p) {
  for (const auto& v : m.vertices)
    if ((v - p).norm() < 1e-6) return true;
  return false;
}

TEST_F(ImportTest, ZUpXForwardSourceBecomesYUpModel) {
  ImportOptions o;
  o.up = Axis::pos_z;
  o.forward = Axis::pos_x;
  const Model m = import_model(write("box.obj", box_with_marker_obj()), o);
  // Source x (4) -> model x; source z (1) -> model y (up); source y (2) -> model z.
  EXPECT_TRUE(m.size().isApprox(V3(4, 1, 2), 1e-9)) << m.size().transpose();
  // z = x cross y: source +y (left) becomes model -z. The marker corner at source
  // (3.5, 1.5, 0.5) -> model (3.5, 0.5, -1.5) (the file's own origin is kept).
  EXPECT_TRUE(has_vertex(m, V3(3.5, 0.5, -1.5)));
  // A rotation, not a mirror: triangles still face outward.
  EXPECT_GT(test::signed_volume(m.vertices, test::all_triangles(m)), 0.0);

  o.forward = Axis::pos_y;  // forward = source +y, right = +y cross +z = source +x
  const Model m2 = import_model(write("box2.obj", box_with_marker_obj()), o);
  EXPECT_TRUE(m2.size().isApprox(V3(2, 1, 4), 1e-9)) << m2.size().transpose();
  // Marker corner (3.5, 1.5, 0.5) -> (x, y, z) = (source y, source z, source x).
  EXPECT_TRUE(has_vertex(m2, V3(1.5, 0.5, 3.5)));
}

// By default a pose refers to the frame the user's file has: only units and axes
// change. The box spans (0, 0, 0) to (4000, 2000, 1000) mm in the file.
TEST_F(ImportTest, TheFilesOwnFrameIsKeptByDefault) {
  ImportOptions o;
  o.metres_per_unit = 0.001;
  const Model m = import_model(write("mm.obj", box_with_marker_obj(1000.0)), o);
  EXPECT_TRUE(m.bbox_min().isApprox(V3(0, 0, 0), 1e-9)) << m.bbox_min().transpose();
  EXPECT_TRUE(m.bbox_max().isApprox(V3(4, 2, 1), 1e-9)) << m.bbox_max().transpose();
}

TEST_F(ImportTest, UnitScaleAndRecentring) {
  ImportOptions o;
  o.recentre = true;
  o.metres_per_unit = 0.001;  // millimetres
  const Model m = import_model(write("mm.obj", box_with_marker_obj(1000.0)), o);
  EXPECT_TRUE(m.size().isApprox(V3(4, 2, 1), 1e-9)) << m.size().transpose();
  EXPECT_TRUE(m.bbox_min().isApprox(V3(-2, -1, -0.5), 1e-9));
  EXPECT_TRUE(m.bbox_max().isApprox(V3(2, 1, 0.5), 1e-9));
  EXPECT_LT(test::max_plane_deviation(m), 1e-9) << "face planes follow the recentring";
}

TEST_F(ImportTest, FitSizeScalesEachAxisToTheBox) {
  // The 4 x 2 x 1 m box (with its marker) fitted to 12.34 x 2.85 x 2.63: each axis its
  // own scale (3.085, 1.425, 2.63), about the bbox centre; volume scales by their product.
  ImportOptions o;
  o.fit_size_m = V3(12.34, 2.85, 2.63);
  const std::string file = write("box.obj", box_with_marker_obj(1.0));
  const Model plain = import_model(file, ImportOptions{});
  const Model m = import_model(file, o);
  EXPECT_TRUE(m.size().isApprox(V3(12.34, 2.85, 2.63), 1e-9)) << m.size().transpose();
  const V3 centre = 0.5 * (plain.bbox_min() + plain.bbox_max());
  EXPECT_TRUE((0.5 * (m.bbox_min() + m.bbox_max())).isApprox(centre, 1e-9)) << "scaled about the centre";
  const double scales = (12.34 / 4) * (2.85 / 2) * (2.63 / 1);
  EXPECT_NEAR(test::signed_volume(m.vertices, test::all_triangles(m)),
              scales * test::signed_volume(plain.vertices, test::all_triangles(plain)), 1e-6)
      << "outward winding kept";
  EXPECT_LT(test::max_plane_deviation(m), 1e-9);
  o.fit_size_m = V3(1, 0, 1);
  EXPECT_THROW(import_model(file, o), InputError);
  o.fit_size_m = V3(1, 1, 2000);
  EXPECT_THROW(import_model(file, o), InputError);
  // A flat mesh (one triangle) has no height to scale.
  o.fit_size_m = V3(1, 1, 1);
  try {
    import_model(write("flat.obj", "v 0 0 0\nv 1 0 0\nv 0 0 1\nf 1 2 3\n"), o);
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("flat along the model's y"), std::string::npos) << e.what();
  }
}

TEST(Axis, ParsesAndPrintsSignedAxes) {
  EXPECT_EQ(axis_from_string("+z"), Axis::pos_z);
  EXPECT_EQ(axis_from_string("z"), Axis::pos_z);
  EXPECT_EQ(axis_from_string("-X"), Axis::neg_x);
  EXPECT_EQ(axis_from_string("-y"), Axis::neg_y);
  EXPECT_FALSE(axis_from_string(""));
  EXPECT_FALSE(axis_from_string("+"));
  EXPECT_FALSE(axis_from_string("+w"));
  EXPECT_FALSE(axis_from_string("xy"));
  for (Axis a : {Axis::pos_x, Axis::neg_x, Axis::pos_y, Axis::neg_y, Axis::pos_z, Axis::neg_z})
    EXPECT_EQ(axis_from_string(to_string(a)), a);
}

// Expects import_model to throw InputError naming `path` (never crash).
void expect_input_error(const std::string& path, const ImportOptions& o = {}, const std::string& key = "") {
  try {
    import_model(path, o);
    ADD_FAILURE() << "no InputError for " << path;
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), path);
    if (!key.empty()) {
      EXPECT_EQ(e.key(), key);
    }
    EXPECT_FALSE(e.problem().empty());
  }
}

TEST_F(ImportTest, BadFilesAreInputErrors) {
  expect_input_error((dir_ / "missing.obj").string());
  fs::create_directories(dir_ / "folder.obj");
  expect_input_error((dir_ / "folder.obj").string());
  expect_input_error(write("empty.obj", ""));
  constexpr char binary_junk[] = "\x01\x02\xff\xfe not a mesh \x00\x13";
  expect_input_error(write("garbage.stl", std::string(binary_junk, sizeof binary_junk - 1)));
  expect_input_error(write("garbage.ply", "ply\nthis is not a header\n"));
  expect_input_error(write("garbage.obj", "hello world\nthis is not an obj\n"));
  expect_input_error(write("garbage.xyzzy", "v 0 0 0\n"));
  expect_input_error(write("lines_only.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nl 1 2\nl 2 3\n"));
  expect_input_error(write("all_degenerate.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n"));
}

TEST_F(ImportTest, TruncatedFilesAreInputErrorsOrLoadOnlyCompleteTriangles) {
  // A truncated file may be rejected, or loaded up to its last complete triangle;
  // it must never crash or invent geometry.
  auto check = [&](const std::string& path, std::size_t max_triangles) {
    try {
      ImportReport r;
      const Model m = import_model(path, {}, &r);
      EXPECT_LE(r.source_triangles, max_triangles) << path;
      EXPECT_GT(m.triangle_count(), 0u);
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), path);
    }
  };
  const std::string obj = obj_text(cube(1.0));
  check(write("cut.obj", obj.substr(0, obj.size() - 9)), 12);
  check(write("cut_in_vertices.obj", obj.substr(0, 40)), 0);
  // Binary STL: header, count 12, then only 3 of the 12 records.
  std::string stl(80, ' ');
  const std::uint32_t n = 12;
  stl.append(reinterpret_cast<const char*>(&n), 4);
  stl.append(std::string(3 * 50, '\0'));
  expect_input_error(write("cut.stl", stl));
  // Binary PLY declaring 8 vertices and 12 faces, cut inside the vertex list.
  std::string ply =
      "ply\nformat binary_little_endian 1.0\nelement vertex 8\nproperty float x\nproperty float y\n"
      "property float z\nelement face 12\nproperty list uchar int vertex_indices\nend_header\n";
  ply.append(std::string(20, '\0'));
  check(write("cut.ply", ply), 0);
}

TEST_F(ImportTest, RejectsBadAxesAndUnits) {
  const std::string path = write("box.obj", obj_text(cube(1.0)));
  ImportOptions o;
  o.up = Axis::pos_x;
  o.forward = Axis::pos_x;
  expect_input_error(path, o, "up/forward");
  o.forward = Axis::neg_x;
  expect_input_error(path, o, "up/forward");
  o = {};
  o.metres_per_unit = 0;
  expect_input_error(path, o, "metres_per_unit");
  o.metres_per_unit = -1;
  expect_input_error(path, o, "metres_per_unit");
  o = {};
  o.coplanar_tolerance_m = -1;
  expect_input_error(path, o, "coplanar_tolerance_m");
}

// Real vehicle meshes from Project Chrono (x forward, y left, z up, metres).
std::optional<std::string> chrono_mesh(const std::string& relative) {
  const fs::path p = fs::path(MODELVIEW_SHARED_DIR) / "data" / "chrono-vehicle-meshes" / relative;
  if (!fs::exists(p)) return std::nullopt;
  return p.string();
}

Model load_chrono(const std::string& path, ImportReport& r, double& seconds) {
  ImportOptions o;
  o.up = Axis::pos_z;
  o.forward = Axis::pos_x;
  const auto t0 = std::chrono::steady_clock::now();
  Model m = import_model(path, o, &r);
  seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("%s: %zu triangles (%zu degenerate dropped) -> %zu faces, %zu edges, %zu vertices; size %.3f x %.3f x %.3f m; %.3f s\n",
              path.c_str(), r.source_triangles, r.degenerate_triangles_dropped, r.merged_faces, r.edges,
              m.vertices.size(), m.size().x(), m.size().y(), m.size().z(), seconds);
  return m;
}

TEST(ChronoMeshes, M113ChassisLoadsYUpAtTrueSize) {
  const auto path = chrono_mesh("M113/meshes/Chassis.obj");
  if (!path) GTEST_SKIP() << "shared data absent";
  ImportReport r;
  double seconds = 0;
  const Model m = load_chrono(*path, r, seconds);
  // SOURCE.md: bbox x [-4.90, 0.50], y [-1.34, 1.34], z [-0.18, 2.25] (source frame).
  EXPECT_NEAR(m.size().x(), 5.40, 0.03);  // length
  EXPECT_NEAR(m.size().y(), 2.43, 0.03);  // height (source z)
  EXPECT_NEAR(m.size().z(), 2.68, 0.03);  // width (source y)
  EXPECT_LT(m.size().y(), m.size().x());
  // The file's frame, axes converted: model x = source x, y = source z, z = -source y.
  EXPECT_TRUE(m.bbox_min().isApprox(V3(-4.90, -0.18, -1.34), 0.01)) << m.bbox_min().transpose();
  EXPECT_GT(r.source_triangles, 5000u);
  EXPECT_LT(r.merged_faces, r.source_triangles * 3 / 4) << "flat armour plates merge";
  EXPECT_GT(r.edges, r.merged_faces);
  EXPECT_LT(r.edges, 3 * r.source_triangles);
  EXPECT_LE(test::max_plane_deviation(m), ImportOptions{}.coplanar_tolerance_m);
}

TEST(ChronoMeshes, HmmwvChassisLoadsAtTrueSize) {
  const auto path = chrono_mesh("hmmwv/hmmwv_chassis_simple.obj");
  if (!path) GTEST_SKIP() << "shared data absent";
  ImportReport r;
  double seconds = 0;
  const Model m = load_chrono(*path, r, seconds);
  EXPECT_GT(m.size().x(), 4.6);
  EXPECT_LT(m.size().x(), 5.0);
  EXPECT_LT(m.size().y(), m.size().x());
  EXPECT_GT(m.size().z(), m.size().y() * 0.8) << "a Humvee is wider than it is tall";
  EXPECT_LT(r.merged_faces, r.source_triangles);
  EXPECT_GT(r.edges, 0u);
}

}  // namespace
}  // namespace mv
