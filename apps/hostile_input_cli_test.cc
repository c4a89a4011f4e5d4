// Hostile input as a user would give it (issue 11): every case ends in
// `error: <file>: ...` with exit status 2, writes nothing and changes no input.
// The inputs are made here (so the suite needs nothing outside the repo) and, when
// ../shared/badinput is present, its files are run with the commands its README gives.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <unistd.h>

#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>

#include "apps/cli_test_support.h"

namespace {
using namespace mv_cli_test;

void expect_clear_error(const Result& r, const std::string& needle) {
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_EQ(r.err.rfind("error: ", 0), 0u) << r.err;
  EXPECT_NE(r.err.find(needle), std::string::npos) << "expected '" << needle << "' in: " << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "one line: " << r.err;
}

// A simulated frame to point hostile traces and outputs at.
// Made once per test process; removed when the process exits.
const TempDir& frame_dir() {
  static const TempDir dir;
  static const bool made = [] {
    const Result r = run(dir, "simulate --out F --seed 1");
    EXPECT_EQ(r.status, 0) << r.err;
    return true;
  }();
  (void)made;
  return dir;
}

std::string scene_text(const TempDir& dir) { return slurp(dir.file("F/scene.yaml")); }

std::string replaced(std::string s, const std::string& from, const std::string& to) {
  const std::size_t at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) s.replace(at, from.size(), to);
  return s;
}

// ---- inputs that crashed, hung or ate memory (../shared/badinput/README.md) ----

// `s` with the list that follows the first `anchor` after `after` replaced by `list`.
std::string with_list(std::string s, const std::string& after, const std::string& anchor, const std::string& list) {
  const std::size_t from = s.find(anchor, s.find(after));
  EXPECT_NE(from, std::string::npos) << anchor;
  if (from == std::string::npos) return s;
  const std::size_t open = s.find('[', from), close = s.find(']', open);
  return s.replace(open, close - open + 1, list);
}

TEST(HostileInput, FarPosesAreRefusedWithTheirKey) {
  const TempDir& d = frame_dir();
  const std::string s = scene_text(d);
  // The platform 1e19 m away (an Embree assertion at 7e16a44), a LADAR mounting 1e10 m
  // off and a model 1e9 m off axis (SIGSEGV in sample_surface).
  const std::pair<std::string, std::string> cases[] = {
      {with_list(s, "rig:", "translation:", "[0, 0, 1e19]"), "rig.platform_from_world.translation: translation 1e+19 m"},
      {with_list(s, "- name: ladar", "translation:", "[1e10, 0, 0]"), "sensors[2].sensor_from_platform.translation: translation 1e+10 m"},
      {with_list(s, "world_from_model:", "translation:", "[1e9, 0, 0]"), "models[0].world_from_model.translation: translation 1e+09 m"},
  };
  for (const auto& [text, needle] : cases) {
    d.write("F/far.yaml", text);
    for (const char* command : {"render F/far.yaml --view model --out o.png", "match F/far.yaml --out r.yaml", "info F/far.yaml"}) {
      SCOPED_TRACE(command);
      const Result r = run(d, command);
      expect_clear_error(r, "F/far.yaml: " + needle + " is beyond the 10 km limit");
    }
  }
  EXPECT_FALSE(fs::exists(d.file("o.png")));
  EXPECT_FALSE(fs::exists(d.file("r.yaml")));
}

TEST(HostileInput, DeeplyNestedGltfNodesFailFast) {
  TempDir d;
  std::string nodes;
  for (int i = 0; i < 20000; ++i) nodes += (i ? "," : "") + std::string("{\"children\": [") + std::to_string(i + 1) + "]}";
  nodes += ",{}";
  d.write("deep.gltf", "{\"asset\": {\"version\": \"2.0\"}, \"scene\": 0, \"scenes\": [{\"nodes\": [0]}], \"nodes\": [" + nodes + "]}");
  const Result r = run(d, "simulate --model deep.gltf --out OUT");
  expect_clear_error(r, "deep.gltf");
  EXPECT_NE(r.err.find("levels deep"), std::string::npos);
  EXPECT_FALSE(fs::exists(d.file("OUT")));
}

TEST(HostileInput, DeeplyNestedJsonFailsFast) {
  TempDir d;
  d.write("deep.gltf", "{\"asset\": {\"version\": \"2.0\"}, \"extras\": " + std::string(200000, '[') + std::string(200000, ']') + "}");
  const Result r = run(d, "simulate --model deep.gltf --out OUT");
  expect_clear_error(r, "deep.gltf");
  EXPECT_NE(r.err.find("nested more than"), std::string::npos);
}

TEST(HostileInput, ExponentialNodeGraphIsRefusedBeforeItIsInstantiated) {
  TempDir d;
  // Node i has children i+1 and i+2: 2^30 instances from 32 nodes and a 1.4 KB file.
  std::string nodes;
  for (int i = 0; i < 32; ++i) {
    nodes += i ? "," : "";
    nodes += i < 30 ? "{\"mesh\": 0, \"children\": [" + std::to_string(i + 1) + ", " + std::to_string(i + 2) + "]}" : "{\"mesh\": 0}";
  }
  d.write("dag.gltf", "{\"asset\": {\"version\": \"2.0\"}, \"scene\": 0, \"scenes\": [{\"nodes\": [0]}], \"nodes\": [" + nodes +
                          "], \"meshes\": [{\"primitives\": [{\"attributes\": {\"POSITION\": 0}}]}], \"accessors\": "
                          "[{\"componentType\": 5126, \"count\": 3, \"type\": \"VEC3\"}]}");
  const Result r = run(d, "simulate --model dag.gltf --out OUT");
  expect_clear_error(r, "dag.gltf");
  EXPECT_NE(r.err.find("node instances"), std::string::npos);
}

TEST(HostileInput, PlyWithoutEndHeaderDoesNotHang) {
  TempDir d;
  d.write("h.ply", "ply\nformat ascii 1.0\n");
  const Result r = run(d, "simulate --model h.ply --out OUT");
  expect_clear_error(r, "h.ply");
  EXPECT_NE(r.err.find("end_header"), std::string::npos);
}

// A PNG whose header declares 32768 x 32768: refused from the header, never decoded.
std::string png_header_only(std::uint32_t w, std::uint32_t h) {
  std::string png = "\x89PNG\r\n\x1a\n";
  auto be32 = [&](std::uint32_t v) {
    for (int s = 24; s >= 0; s -= 8) png += static_cast<char>((v >> s) & 0xff);
  };
  be32(13);
  png += "IHDR";
  be32(w);
  be32(h);
  png += std::string("\x08\x06\x00\x00\x00", 5);
  be32(0);  // CRC, not checked before the size is
  png += std::string("\0\0\0\0IEND\xae\x42\x60\x82", 12);
  return png;
}

TEST(HostileInput, ImageBombIsRefusedFromItsHeader) {
  const TempDir& d = frame_dir();
  fs::create_directories(d.file("bomb"));
  d.write("bomb/color.png", png_header_only(32768, 32768));
  d.write("bomb/scene.yaml", replaced(scene_text(d), "data: color.png", "data: color.png\n    # the bomb"));
  for (const char* f : {"flir.png", "ladar.png"}) fs::copy_file(d.file(std::string("F/") + f), d.file(std::string("bomb/") + f), fs::copy_options::overwrite_existing);
  const Result r = run(d, "info bomb/scene.yaml");
  expect_clear_error(r, "bomb/color.png");
  EXPECT_NE(r.err.find("image is 32768x32768 but the intrinsics say 720x480"), std::string::npos);
}

TEST(HostileInput, HugeSparseFilesAreRefusedBeforeTheyAreRead) {
  const TempDir& d = frame_dir();
  fs::create_directories(d.file("sparse"));
  for (const char* f : {"sparse/scene.yaml", "sparse/color.png", "sparse/palette.txt"}) {
    d.write(f, "\x89PNG\r\n\x1a\n");
    fs::resize_file(d.file(f), std::uintmax_t{3} << 30);  // 3 GB of holes
  }
  expect_clear_error(run(d, "info sparse/scene.yaml"), "more than the 16.0 MB limit");
  d.write("F/sparse.yaml", replaced(scene_text(d), "data: color.png", "data: ../sparse/color.png"));
  expect_clear_error(run(d, "info F/sparse.yaml"), "sparse/color.png': is 3.0 GB");
  expect_clear_error(run(d, "render F/scene.yaml --view range-3d --palette sparse/palette.txt --out p.png"),
                     "sparse/palette.txt: is 3.0 GB");
  fs::remove_all(d.file("sparse"));
}

// ---- inputs accepted though wrong ----

TEST(HostileInput, OutOfRangeFaceIndicesAreRefusedNotClamped) {
  TempDir d;
  d.write("bad.off", "OFF\n4 2 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 1 2\n3 0 1 9\n");
  expect_clear_error(run(d, "simulate --model bad.off --out OUT"), "vertex index 9 is out of range (the file has 4 vertices)");
  // glTF: four triangles of a tetrahedron, the last naming vertex 9 of 4 (an embedded buffer).
  // Positions: 4 x VEC3 float; indices: 12 x uint16 (0,2,1, 0,1,3, 0,3,2, 1,2,9).
  const char* gltf = R"({"asset":{"version":"2.0"},"scenes":[{"nodes":[0]}],"scene":0,"nodes":[{"mesh":0}],
"meshes":[{"primitives":[{"attributes":{"POSITION":0},"indices":1}]}],
"accessors":[{"bufferView":0,"componentType":5126,"count":4,"type":"VEC3","min":[0,0,0],"max":[1,1,1]},
{"bufferView":1,"componentType":5123,"count":12,"type":"SCALAR"}],
"bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":48},{"buffer":0,"byteOffset":48,"byteLength":24}],
"buffers":[{"byteLength":72,"uri":"data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAAAAAAAAAAAAAAAIA/AAACAAEAAAABAAMAAAADAAIAAQACAAkA"}]})";
  d.write("bad.gltf", gltf);
  expect_clear_error(run(d, "simulate --model bad.gltf --out OUT"), "1 of 4 triangles have vertex indices out of range");
  // The same file with the last index in range imports.
  std::string good = gltf;
  good.replace(good.find("AQACAAkA"), 8, "AQACAAMA");
  d.write("good.gltf", good);
  EXPECT_EQ(run(d, "simulate --model good.gltf --out OK").status, 0);
}

TEST(HostileInput, AbsurdValuesInScenesAreRefusedWithTheirKey) {
  const TempDir& d = frame_dir();
  const std::string s = scene_text(d);
  d.write("F/k1.yaml", replaced(s, "height: 480}", "height: 480, distortion: {k1: 1e308}}"));
  expect_clear_error(run(d, "info F/k1.yaml"), "sensors[0].intrinsics.distortion: coefficients must be within +-1000 (got 1e+308)");
  d.write("F/ctl.yaml", replaced(s, "- name: apc", "- name: \"ap\\x1b[31mc\""));
  expect_clear_error(run(d, "info F/ctl.yaml"), "models[0].name: must not contain control characters");
  d.write("F/zq.yaml", with_list(s, "rig:", "quaternion_wxyz:", "[0, 0, 0, 0]"));
  expect_clear_error(run(d, "info F/zq.yaml"), "rig.platform_from_world.rotation.quaternion_wxyz: quaternion must have unit length, its norm is 0");
}

// A trace line of a real search, edited.
std::string first_trace_line(const TempDir& d) {
  static std::string line = [&] {
    const Result r = run(d, "match F/scene.yaml --init perturb --out R.yaml --trace T.jsonl");
    EXPECT_EQ(r.status, 0) << r.err;
    std::ifstream in(d.file("T.jsonl"));
    std::string l;
    std::getline(in, l);
    return l;
  }();
  return line;
}

TEST(HostileInput, BadTraceStepsAreRefusedWithTheirLine) {
  const TempDir& d = frame_dir();
  const std::string line = first_trace_line(d);
  ASSERT_FALSE(line.empty());
  const auto trace_error = [&](const std::string& edited, const std::string& needle) {
    d.write("bad.jsonl", edited + "\n");
    const Result r = run(d, "render F/scene.yaml --trace bad.jsonl --step 0 --view color-overlay --out t.png");
    expect_clear_error(r, "bad.jsonl: line 1: bad trace step: " + needle);
    EXPECT_FALSE(fs::exists(d.file("t.png")));
  };
  const nlohmann::json step = nlohmann::json::parse(line);
  nlohmann::json far = step, zero = step, fractional = step, offset = step;
  far["platform_from_world"]["t_m"][2] = 1e20;
  trace_error(far.dump(), "platform_from_world: translation 1e+20 m is beyond the 10 km limit");
  zero["platform_from_world"]["q_wxyz"] = {0, 0, 0, 0};
  trace_error(zero.dump(), "platform_from_world.q_wxyz must be a unit quaternion");
  fractional["step"] = 1.5;
  trace_error(fractional.dump(), "step must be a whole number, got 1.5");
  offset["ladar_offset_m"] = {1e20, 0};
  trace_error(offset.dump(), "ladar_offset_m must be two finite numbers within 10000 m");
  trace_error(step.dump().substr(0, 40), "");  // cut short: bad JSON
}

// ---- outputs never destroy inputs ----

TEST(HostileInput, AnOutputThatIsAnInputIsRefusedAndTheInputKept) {
  const TempDir& d = frame_dir();
  const std::string scene = slurp(d.file("F/scene.yaml")), color = slurp(d.file("F/color.png")),
                    flir = slurp(d.file("F/flir.png"));
  expect_clear_error(run(d, "match F/scene.yaml --out F/scene.yaml"), "is also an input of this run");
  expect_clear_error(run(d, "match F/scene.yaml --out F/../F/scene.yaml"), "is also an input of this run");
  expect_clear_error(run(d, "render F/scene.yaml --view color --out F/color.png"), "is also an input of this run");
  expect_clear_error(run(d, "render F/scene.yaml --view model --out F/scene.yaml"), "this output is written as .png");
  expect_clear_error(run(d, "render F/scene.yaml --all F"), "is also an input of this run");
  d.write("pal.png", "0 0 0\n255 255 255\n");
  const std::string palette = slurp(d.file("pal.png"));
  expect_clear_error(run(d, "render F/scene.yaml --view range-3d --palette pal.png --out pal.png"), "is also an input of this run");
  fs::create_symlink(d.file("F/scene.yaml"), d.file("link.yaml"));
  expect_clear_error(run(d, "match F/scene.yaml --out link.yaml"), "is also an input of this run");
  expect_clear_error(run(d, "match F/scene.yaml --out r.yaml --trace r.yaml"), "--trace");
  EXPECT_EQ(slurp(d.file("F/scene.yaml")), scene);
  EXPECT_EQ(slurp(d.file("F/color.png")), color);
  EXPECT_EQ(slurp(d.file("F/flir.png")), flir);
  EXPECT_EQ(slurp(d.file("pal.png")), palette);
  EXPECT_TRUE(fs::is_symlink(d.file("link.yaml")));
  fs::remove(d.file("link.yaml"));
}

TEST(HostileInput, FifosAndDevicesAtAnOutputAreNeverReplaced) {
  const TempDir& d = frame_dir();
  ASSERT_EQ(::mkfifo(d.file("fifo.png").c_str(), 0600), 0);
  ASSERT_EQ(::mkfifo(d.file("fifo.jsonl").c_str(), 0600), 0);
  expect_clear_error(run(d, "render F/scene.yaml --view model --out fifo.png"), "fifo.png: --out: exists and is a FIFO");
  expect_clear_error(run(d, "match F/scene.yaml --out r.yaml --trace fifo.jsonl"), "exists and is a FIFO");
  EXPECT_TRUE(fs::is_fifo(d.file("fifo.png")));
  EXPECT_TRUE(fs::is_fifo(d.file("fifo.jsonl")));
  EXPECT_FALSE(fs::exists(d.file("r.yaml")));
  // A private character device (the null device's numbers) needs root to make.
  if (::mknod(d.file("null.png").c_str(), S_IFCHR | 0666, makedev(1, 3)) == 0) {
    expect_clear_error(run(d, "render F/scene.yaml --view model --out null.png"), "exists and is a character device");
    EXPECT_TRUE(fs::is_character_file(d.file("null.png")));
    fs::remove(d.file("null.png"));
  }
  fs::remove(d.file("fifo.png"));
  fs::remove(d.file("fifo.jsonl"));
}

// ---- command-line errors in the one error form ----

TEST(HostileInput, CommandLineErrorsReadLikeEveryOtherError) {
  const TempDir& d = frame_dir();
  const std::pair<const char*, const char*> cases[] = {
      {"", "<command line>: no subcommand given"},
      {"frobnicate", "<command line>: unknown subcommand 'frobnicate'"},
      {"render F/scene.yaml --view model --out o.png --size 12x12x12", "--size: expected WxH"},
      {"render F/scene.yaml --view range-3d --out o.png --sensor-depth nan,nan", "--sensor-depth: expected MIN,MAX"},
      {"render F/scene.yaml --view range-3d --out o.png --sensor-depth 5,2", "--sensor-depth: expected MIN,MAX"},
      {"render F/scene.yaml --trace T.jsonl --step abc --view model --out o.png", "--step: expected a number, got 'abc'"},
      {"render F/scene.yaml --view model --out o.jpg", "--out: 'o.jpg': this output is written as .png"},
      {"match F/scene.yaml --out r.txt", "--out: 'r.txt': this output is written as .yaml, .yml"},
      {"simulate --out S --seed -1", "--seed: expected a whole number"},
      {"simulate --out S --seed 18446744073709551616", "--seed: is larger than 18446744073709551615"},
      {"view --msaa 0", "--msaa"},
      {"match", "scene: is required"},
  };
  for (const auto& [args, needle] : cases) {
    SCOPED_TRACE(args);
    expect_clear_error(run(d, args), std::string("error: ") + (needle[0] == '<' ? "" : "<command line>: ") + needle);
  }
  EXPECT_FALSE(fs::exists(d.file("S")));
  EXPECT_FALSE(fs::exists(d.file("o.png")));
}

// ---- ../shared/badinput, with the commands of its README ----

TEST(HostileInput, EverySharedBadInputIsAClearError) {
  const fs::path bad = fs::path(MODELVIEW_SHARED_DIR) / "badinput";
  if (!fs::is_directory(bad)) GTEST_SKIP() << bad << " is absent";
  const TempDir& d = frame_dir();
  int cases = 0;
  for (const auto& entry : fs::directory_iterator(bad)) {
    const std::string name = entry.path().filename().string(), file = quote(entry.path().string());
    std::vector<std::string> commands;
    const std::string ext = entry.path().extension().string();
    if (name == "resource_png_bomb.yaml") commands = {"info " + file};
    else if (ext == ".yaml") commands = {"render " + file + " --view model --out o.png", "match " + file + " --out r.yaml", "info " + file};
    else if (ext == ".jsonl") commands = {"render F/scene.yaml --trace " + file + " --step 0 --view color-overlay --out o.png"};
    else if (ext == ".gltf" || ext == ".ply") commands = {"simulate --model " + file + " --out OUT"};
    for (const std::string& c : commands) {
      SCOPED_TRACE(c);
      const Result r = run(d, c);
      expect_clear_error(r, name == "resource_png_bomb.yaml" ? "resource_png_bomb_32768_rgba8.png" : name);
      ++cases;
    }
    if (name == "resource_png_bomb.yaml") EXPECT_NE(run(d, "info " + file).err.find("32768x32768"), std::string::npos);
  }
  EXPECT_GE(cases, 12);
  for (const char* out : {"o.png", "r.yaml", "OUT"}) EXPECT_FALSE(fs::exists(d.file(out))) << out;
}

}  // namespace

namespace {
using namespace mv_cli_test;

TEST(MatchOptionsCli, FileSetAndFlagsApplyInOrderAndBadOnesAreNamed) {
  TempDir d;
  d.write("o.yaml", "coarse:\n  blur_px: 2\nrestarts.count: 3\ninit: truth\n");
  const Result r = run(d, "match --options o.yaml --set restarts.count=2 --init perturb --print-options");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("coarse.blur_px: 2  #"), std::string::npos);
  EXPECT_NE(r.out.find("restarts.count: 2  #"), std::string::npos);  // --set after the file
  EXPECT_NE(r.out.find("init: perturb  #"), std::string::npos);      // the flag last
  d.write("bad.yaml", "coarse:\n  blur_px: 2\nrestarts: {count: 12}\n");
  const Result bad = run(d, "match --options bad.yaml --print-options");
  EXPECT_EQ(bad.status, 2);
  EXPECT_EQ(bad.err, "error: bad.yaml: restarts.count: must be within [0, 10], got 12 (line 3)\n");
  const Result unknown = run(d, "match --set coarse.blurpx=3 --print-options");
  EXPECT_EQ(unknown.status, 2);
  EXPECT_NE(unknown.err.find("coarse.blurpx: unknown match option (nearest: coarse.blur_px"), std::string::npos) << unknown.err;
}

}  // namespace

namespace mv {
namespace {

// Recordings: a damaged sweep in a lidar scene, a PCD bomb header, a KITTI folder with
// a broken label, an MS2 calibration cut short: one clear line each, exit 2.
TEST(HostileInput, DamagedRecordingsAreRefusedByName) {
  const TempDir& d = frame_dir();
  std::filesystem::create_directories(d.file("R"));
  d.write("R/sweep.bin", std::string(17, '\x01'));
  d.write("R/bomb.pcd",
          "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 300000000\nHEIGHT 1\nPOINTS 300000000\n"
          "DATA binary_compressed\nabcdefgh");
  const std::string lidar = "modelview_scene: 2\nrig:\n  mode: full\n  platform_from_world: {translation: [0, 0, 10]}\n"
                            "sensors:\n  - name: velo\n    kind: range\n    lidar: {beams: {count: 64, top_deg: 2, bottom_deg: -24.9}, columns: 2048}\n"
                            "    data: DATA\nmodels:\n  - name: apc\n    source: builtin:apc\n";
  d.write("R/a.yaml", replaced(lidar, "DATA", "sweep.bin"));
  expect_clear_error(run(d, "info R/a.yaml"), "17 bytes is not a whole number of 16-byte points");
  d.write("R/b.yaml", replaced(lidar, "DATA", "bomb.pcd"));
  expect_clear_error(run(d, "info R/b.yaml"), "point limit");
  for (const char* sub : {"calib", "image_2", "velodyne", "label_2"}) std::filesystem::create_directories(d.file(std::string("K/") + sub));
  d.write("K/calib/000000.txt", "P0: 1 0 0 0 0 1 0 0 0 0 1 0\n");
  d.write("K/image_2/000000.png", slurp(d.file("F/color.png")));
  d.write("K/velodyne/000000.bin", std::string(32, '\0'));
  expect_clear_error(run(d, "import kitti K --frame 000000 --out K/out/scene.yaml"), "P1: missing");
  expect_clear_error(run(d, "import kitti K --frame ../../etc --out K/out/scene.yaml"), "--frame");
  // An MS2 frame whose calibration dump is cut short.
  std::filesystem::create_directories(d.file("M/left"));
  d.write("M/left/000000_rgb.png", slurp(d.file("F/color.png")));
  d.write("M/left/000000_thr.png", slurp(d.file("F/flir.png")));
  d.write("M/calib.txt", "K_rgbL:\n [[764.5 0. 579.5]\n [0. 764.5 153.0]\n");
  expect_clear_error(run(d, "import ms2 M --frame 000000 --out M/out/scene.yaml"), "M/calib.txt: <K_rgbL>: its matrix is not closed");
}

}  // namespace
}  // namespace mv
