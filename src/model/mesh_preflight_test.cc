#include "model/mesh_preflight.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "geometry/error.h"

namespace mv {
namespace {
namespace fs = std::filesystem;

class Preflight : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("mv_preflight_" + std::to_string(::getpid()) + "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string write(const std::string& name, const std::string& contents) const {
    std::ofstream((dir_ / name), std::ios::binary) << contents;
    return (dir_ / name).string();
  }
  // The problem preflight_mesh_file reports for `contents` as file `name`, or "" when it passes.
  std::string problem(const std::string& name, const std::string& contents, const MeshLimits& limits = {}) const {
    try {
      preflight_mesh_file(write(name, contents), limits);
    } catch (const InputError& e) {
      return e.key().empty() ? e.problem() : e.key() + ": " + e.problem();
    }
    return "";
  }
  fs::path dir_;
};

std::string gltf(const std::string& nodes, const std::string& extra = "") {
  return R"({"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [)" + nodes + "]" + extra + "}";
}
const char* kOneMesh =
    R"(, "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
       "accessors": [{"count": 8}, {"count": 36}])";

TEST_F(Preflight, NodeChainsDeeperThanTheLimitAreRefused) {
  const auto chain = [](int n) {
    std::string s;
    for (int i = 0; i < n; ++i) s += (i ? "," : "") + std::string(R"({"children": [)") + std::to_string(i + 1) + "]}";
    return s + ",{}";
  };
  MeshLimits limits;
  limits.max_node_depth = 10;
  EXPECT_EQ(problem("ok.gltf", gltf(chain(9)), limits), "");  // 10 levels
  EXPECT_EQ(problem("deep.gltf", gltf(chain(10)), limits), "nodes: the node tree is more than 10 levels deep");
}

TEST_F(Preflight, CyclesAndIndicesOutOfRangeAreNamed) {
  EXPECT_EQ(problem("cycle.gltf", gltf(R"({"children": [1]}, {"children": [0]})")),
            "nodes[0]: the node graph has a cycle through this node");
  EXPECT_EQ(problem("child.gltf", gltf(R"({"children": [5]})")), "nodes[0].children: index 5 is out of range (nodes has 1)");
  EXPECT_EQ(problem("mesh.gltf", gltf(R"({"mesh": 2})", kOneMesh)), "nodes[0].mesh: index 2 is out of range (meshes has 1)");
}

// Node i instances nodes i+1 and i+2 (a Fibonacci DAG): instances and triangles are
// counted without expanding it. 20 such nodes expand to fib(22) - 1 = 17710 instances.
TEST_F(Preflight, SharedChildrenAreCountedByInstanceNotExpanded) {
  const auto dag = [](int n) {
    std::string s;
    for (int i = 0; i < n; ++i) {
      s += i ? "," : "";
      s += i + 2 < n ? R"({"mesh": 0, "children": [)" + std::to_string(i + 1) + ", " + std::to_string(i + 2) + "]}"
           : i + 1 < n ? R"({"mesh": 0, "children": [)" + std::to_string(i + 1) + "]}"
                       : R"({"mesh": 0})";
    }
    return s;
  };
  // Instances of node k from the root: fib numbers; the total over 20 nodes is
  // sum_{k=1..20} F_k = F_22 - 1 = 17710, each with 12 triangles.
  MeshLimits limits;
  limits.max_node_instances = 17710;
  EXPECT_EQ(problem("ok.gltf", gltf(dag(20), kOneMesh), limits), "");
  limits.max_node_instances = 17709;
  EXPECT_EQ(problem("many.gltf", gltf(dag(20), kOneMesh), limits),
            "nodes: the node graph expands to 17710 node instances (limit 17709)");
  limits.max_node_instances = 1'000'000;
  limits.max_triangles = 17710 * 12 - 1;
  EXPECT_EQ(problem("tris.gltf", gltf(dag(20), kOneMesh), limits),
            "meshes: the model instantiates 212520 triangles (limit 212519)");
  const MeshPreflight counted = preflight_mesh_file(write("n.gltf", gltf(dag(20), kOneMesh)));
  ASSERT_TRUE(counted.declared_triangles.has_value());
  EXPECT_EQ(*counted.declared_triangles, 17710u * 12);
}

TEST_F(Preflight, JsonNestingIsBoundedOutsideStrings) {
  MeshLimits limits;
  limits.max_json_depth = 8;
  EXPECT_EQ(problem("a.gltf", gltf("{}", R"(, "extras": "[[[[[[[[[[[[[[[[[[[[[")"), limits), "");  // inside a string
  EXPECT_EQ(problem("b.gltf", gltf("{}", R"(, "extras": [[[[[[[[0]]]]]]]])"), limits), "JSON is nested more than 8 levels deep");
}

TEST_F(Preflight, PlyHeadersMustEndAndFitTheFile) {
  EXPECT_NE(problem("h.ply", "ply\nformat ascii 1.0\n").find("end_header"), std::string::npos);
  EXPECT_EQ(problem("big.ply", "ply\nformat binary_little_endian 1.0\nelement vertex 1000000000\nproperty float x\nend_header\n"),
            "the header declares 1000000000 elements, more than the 0 bytes after it can hold");
  EXPECT_EQ(problem("typo.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty flaot x\nend_header\n0\n"),
            "line 4: unknown property type 'flaot'");
  EXPECT_EQ(problem("junk.ply", "ply\nformat ascii 1.0\npropertredchar green\nend_header\n"),
            "line 3: unknown PLY header line 'propertredchar green'");
  // Found by fuzz/: "end_headere 12" is not the end of the header, nor is a blank line allowed.
  EXPECT_EQ(problem("glued.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n\nend_headere 1\n0\n"),
            "PLY header must start with 'ply' and end with an end_header line within the first 64 KB");
  EXPECT_EQ(problem("blank.ply", "ply\nformat ascii 1.0\n\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\nend_header\n0 0 0\n"),
            "line 3: blank line in the PLY header");
}

// A tetrahedron: 4 vertices, 4 triangles, ASCII and binary.
const char* kTetraHeader = "element vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
                           "element face 4\nproperty list uchar int vertex_indices\nend_header\n";
const char* kTetraVertices = "0 0 0\n1 0 0\n0 1 0\n0 0 1\n";

TEST_F(Preflight, PlyBodiesMustHoldWhatTheHeaderDeclares) {
  const std::string head = std::string("ply\nformat ascii 1.0\n") + kTetraHeader + kTetraVertices;
  EXPECT_EQ(problem("ok.ply", head + "3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n"), "");
  EXPECT_EQ(problem("idx.ply", head + "3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 9\n"),
            "line 17: face 3: vertex index 9 is out of range (the file has 4 vertices)");
  EXPECT_EQ(problem("two.ply", head + "3 0 2 1\n2 0 1\n3 0 3 2\n3 1 2 3\n"), "line 15: face 1 has 2 vertices; a face needs 3 or more");
  EXPECT_EQ(problem("short.ply", head + "3 0 2 1\n"), "line 14: file ends before face 1");
  EXPECT_EQ(problem("nan.ply", std::string("ply\nformat ascii 1.0\n") + kTetraHeader + "0 0 0\n1 x 0\n"),
            "line 11: 'x' is not a number of type real");
  // Binary: 4 x 12 bytes of vertices, 4 x 13 bytes of faces; one byte short is refused.
  std::string bin = std::string("ply\nformat binary_little_endian 1.0\n") + kTetraHeader;
  const float xyz[12] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};
  bin.append(reinterpret_cast<const char*>(xyz), sizeof xyz);
  const int faces[4][3] = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  for (const auto& f : faces) {
    bin += '\3';
    bin.append(reinterpret_cast<const char*>(f), sizeof f);
  }
  EXPECT_EQ(problem("ok_bin.ply", bin), "");
  EXPECT_EQ(problem("cut_bin.ply", bin.substr(0, bin.size() - 1)), "face 3: a list of 3 values runs past the end of the file");
  std::string bad = bin;
  bad[bad.size() - 4] = 7;  // the last index: 3 -> 7
  EXPECT_EQ(problem("idx_bin.ply", bad), "face 3: vertex index 7 is out of range (the file has 4 vertices)");
}

TEST_F(Preflight, AsciiStlMustHoldWholeFacets) {
  const std::string facet = "facet normal 0 0 1\n outer loop\n  vertex 0 0 0\n  vertex 1 0 0\n  vertex 0 1 0\n endloop\nendfacet\n";
  EXPECT_EQ(problem("ok.stl", "solid x\n" + facet + "endsolid x\n"), "");
  EXPECT_EQ(problem("cut.stl", "solid x\n facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n   vertex 1 0 0\n"),
            "line 6: ASCII STL: expected 'vertex', got the end of the file");
  EXPECT_EQ(problem("none.stl", "solid x\nendsolid x\n"), "ASCII STL holds no facets");
}

TEST_F(Preflight, OffFacesMustNameVerticesTheFileHas) {
  const std::string head = "OFF\n# a comment\n3 1 0\n0 0 0\n1 0 0 0.5 0.5 0.5\n0 1 0\n";
  EXPECT_EQ(problem("ok.off", head + "3 0 1 2\n"), "");
  EXPECT_EQ(problem("bad.off", head + "3 0 1 3\n"), "line 7: face 0: vertex index 3 is out of range (the file has 3 vertices)");
  EXPECT_EQ(problem("short.off", "OFF\n5 0 0\n0 0 0\n"), "line 2: declares 5 vertices and 0 faces, more than a file of 16 bytes can hold");
  EXPECT_EQ(problem("glued.off", "OFF6666666666669 7\n"), "line 1: OFF file must start with the word OFF, COFF, NOFF or CNOFF");
}

TEST_F(Preflight, FormatsOutsideTheListAndOversizedFilesAreRefused) {
  EXPECT_EQ(problem("m.fbx", "Kaydara FBX Binary"),
            "unsupported mesh format '.fbx' (ModelView reads .obj, .ply, .stl, .off, .gltf and .glb)");
  MeshLimits limits;
  limits.max_file_bytes = 10;
  EXPECT_NE(problem("m.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", limits).find("more than the 10 bytes limit"), std::string::npos);
  // A binary STL whose count says more triangles than its bytes hold.
  std::string stl(84, '\0');
  stl[80] = 100;
  EXPECT_EQ(problem("m.stl", stl), "binary STL declares 100 triangles, more than the file holds");
}

}  // namespace
}  // namespace mv

namespace mv {
namespace {

// Found by fuzz/: a binary PLY whose face list had another name crashed assimp.
TEST_F(Preflight, PlyElementsAndListsOutsideVerticesAndFacesAreRefused) {
  const std::string head = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n";
  const std::string vertices = "0 0 0\n1 0 0\n0 1 0\n";
  EXPECT_EQ(problem("list.ply", head + "element face 1\nproperty list uchar int verambient_indices\nend_header\n" + vertices + "3 0 1 2\n"),
            "PLY list property 'verambient_indices' of face is not one ModelView reads (face vertex_indices or vertex_index)");
  EXPECT_EQ(problem("material.ply", head + "element material 1\nproperty float ambient\nend_header\n" + vertices + "0.5\n"),
            "PLY element 'material' is not one ModelView reads (vertex, face)");
  EXPECT_EQ(problem("ok.ply", head + "element face 1\nproperty list uchar int vertex_index\nproperty uchar red\nend_header\n" + vertices +
                                   "3 0 1 2 200\n"),
            "");
}

}  // namespace
}  // namespace mv
