// Point cloud readers: PCD in its three encodings (the compressed one made with
// liblzf's own compressor), KITTI and nuScenes sweeps, their errors, and the shared
// real files against the point counts their sources state.
#include "sensor/point_cloud_io.h"

#include <gtest/gtest.h>
#include <lzf.h>

#include <cmath>
#include <cstring>
#include <functional>
#include <algorithm>
#include <filesystem>
#include <set>
#include <unistd.h>

#include "geometry/error.h"

namespace mv {
namespace {

template <typename T>
void put(std::string& out, T v) {
  out.append(reinterpret_cast<const char*>(&v), sizeof v);
}

std::string header(const std::string& fields, const std::string& size, const std::string& type, int points,
                   const std::string& data) {
  std::string count;
  for (long i = 0; i <= std::count(fields.begin(), fields.end(), ' '); ++i) count += " 1";
  return "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS " + fields + "\nSIZE " + size + "\nTYPE " +
         type + "\nCOUNT" + count + "\nWIDTH " + std::to_string(points) + "\nHEIGHT 1\nVIEWPOINT 1 2 3 1 0 0 0\nPOINTS " +
         std::to_string(points) + "\nDATA " + data + "\n";
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Pcd, AsciiWithAHoleAndAViewpoint) {
  const std::string text = header("x y z intensity", "4 4 4 4", "F F F F", 3, "ascii") +
                           "1.5 -2 3 10\nnan nan nan 0\n\n4 5e-1 -6.25 200\n";
  const PointCloud c = parse_pcd(text, "a.pcd");
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(c.dropped_non_finite, 1u);
  EXPECT_EQ(c.points[0], Eigen::Vector3f(1.5f, -2, 3));
  EXPECT_EQ(c.points[1], Eigen::Vector3f(4, 0.5f, -6.25f));
  EXPECT_EQ(c.intensity, (std::vector<float>{10, 200}));
  EXPECT_TRUE(c.ring.empty());
  EXPECT_EQ(c.cloud_from_sensor.translation, Eigen::Vector3d(1, 2, 3));
}

// Three points with x y z (F4), ring (U2), timestamp (F8), a skipped I1 field.
struct Records {
  float xyz[3][3] = {{1, 2, 3}, {-4, 5.5f, 6}, {7, 8, -9.75f}};
  std::uint16_t ring[3] = {0, 31, 7};
  double time[3] = {0.5, 1.25, 1e9};
  std::int8_t flag[3] = {-1, 2, -3};
};

void expect_records(const PointCloud& c) {
  const Records r;
  ASSERT_EQ(c.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(c.points[i], Eigen::Vector3f(r.xyz[i][0], r.xyz[i][1], r.xyz[i][2])) << i;
    EXPECT_EQ(c.ring[i], r.ring[i]);
    EXPECT_EQ(c.time_s[i], r.time[i]);
  }
  EXPECT_TRUE(c.intensity.empty());
}

const std::string kBinaryFields = "x y z ring timestamp flag";

TEST(Pcd, BinaryRecordAfterRecord) {
  const Records r;
  std::string f = header(kBinaryFields, "4 4 4 2 8 1", "F F F U F I", 3, "binary");
  for (int i = 0; i < 3; ++i) {
    for (int k = 0; k < 3; ++k) put(f, r.xyz[i][k]);
    put(f, r.ring[i]);
    put(f, r.time[i]);
    put(f, r.flag[i]);
  }
  expect_records(parse_pcd(f, "b.pcd"));
  f.pop_back();  // one byte short
  EXPECT_NE(error_of([&] { parse_pcd(f, "b.pcd"); }).find("binary data of"), std::string::npos);
}

TEST(Pcd, BinaryCompressedFieldAfterField) {
  const Records r;
  std::string raw;  // SoA: every x, then every y, ...
  for (int k = 0; k < 3; ++k)
    for (int i = 0; i < 3; ++i) put(raw, r.xyz[i][k]);
  for (int i = 0; i < 3; ++i) put(raw, r.ring[i]);
  for (int i = 0; i < 3; ++i) put(raw, r.time[i]);
  for (int i = 0; i < 3; ++i) put(raw, r.flag[i]);
  std::vector<char> packed(raw.size() * 2 + 16);
  const unsigned n = lzf_compress(raw.data(), static_cast<unsigned>(raw.size()), packed.data(), static_cast<unsigned>(packed.size()));
  ASSERT_GT(n, 0u);
  const std::string head = header(kBinaryFields, "4 4 4 2 8 1", "F F F U F I", 3, "binary_compressed");
  std::string f = head;
  put(f, static_cast<std::uint32_t>(n));
  put(f, static_cast<std::uint32_t>(raw.size()));
  f.append(packed.data(), n);
  expect_records(parse_pcd(f, "c.pcd"));
  // Damaged: the declared sizes disagree with the points, the data, or LZF.
  std::string wrong = head;
  put(wrong, static_cast<std::uint32_t>(n));
  put(wrong, static_cast<std::uint32_t>(raw.size() + 1));
  wrong.append(packed.data(), n);
  EXPECT_NE(error_of([&] { parse_pcd(wrong, "c.pcd"); }).find("the 3 points need"), std::string::npos);
  std::string bomb = head;
  put(bomb, std::uint32_t{4});
  put(bomb, std::uint32_t{4000000000u});
  bomb += "abcd";
  EXPECT_NE(error_of([&] { parse_pcd(bomb, "c.pcd"); }).find("more than the 1.0 GB limit"), std::string::npos)
      << error_of([&] { parse_pcd(bomb, "c.pcd"); });
  std::string small_bomb = head;  // 100 kB from 4 bytes: more than LZF can expand
  put(small_bomb, std::uint32_t{4});
  put(small_bomb, std::uint32_t{100000});
  small_bomb += "abcd";
  EXPECT_NE(error_of([&] { parse_pcd(small_bomb, "c.pcd"); }).find("cannot come from"), std::string::npos);
  std::string corrupt = f;
  corrupt[head.size() + 8] = static_cast<char>(0xff);  // a back-reference before the start
  EXPECT_NE(error_of([&] { parse_pcd(corrupt, "c.pcd"); }).find("does not decompress"), std::string::npos);
}

TEST(Pcd, HeaderErrorsNameTheLine) {
  const std::string good = header("x y z", "4 4 4", "F F F", 1, "ascii") + "1 2 3\n";
  EXPECT_NO_THROW(parse_pcd(good, "h.pcd"));
  const auto replaced = [&](const std::string& from, const std::string& to) {
    std::string s = good;
    s.replace(s.find(from), from.size(), to);
    return error_of([&] { parse_pcd(s, "h.pcd"); });
  };
  EXPECT_NE(replaced("SIZE 4 4 4", "SIZE 4 4").find("SIZE has 2 values for 3 fields"), std::string::npos);
  EXPECT_NE(replaced("TYPE F F F", "TYPE F F Q").find("TYPE must be I, U or F"), std::string::npos);
  EXPECT_NE(replaced("FIELDS x y z", "FIELDS x y w").find("no field 'z'"), std::string::npos);
  EXPECT_NE(replaced("POINTS 1", "POINTS 2").find("is not WIDTH x HEIGHT"), std::string::npos);
  EXPECT_NE(replaced("WIDTH 1", "WIDTH 99999999999").find("point limit"), std::string::npos);
  EXPECT_NE(replaced("DATA ascii", "DATA zip").find("line 11"), std::string::npos);
  EXPECT_NE(replaced("1 2 3\n", "1 2 3 4\n").find("line 12: 4 values"), std::string::npos);
  EXPECT_NE(replaced("1 2 3\n", "1 2 x\n").find("'x' is not a number"), std::string::npos);
  EXPECT_NE(error_of([&] { parse_pcd(std::string(100000, 'a'), "h.pcd"); }).find("unknown header line"), std::string::npos);
  EXPECT_NE(error_of([&] { parse_pcd(std::string(100000, '#'), "h.pcd"); }).find("no DATA line"), std::string::npos);
  EXPECT_NE(error_of([&] { parse_pcd(header("x y z", "4 4 4", "F F F", 5000, "ascii") + "1 2 3\n", "h.pcd"); })
                .find("too short"),
            std::string::npos);
}

TEST(FloatRecords, KittiAndNuScenesSweeps) {
  std::string kitti;
  for (float v : {1.f, 2.f, 3.f, 0.25f, NAN, 0.f, 0.f, 1.f, 4.f, 5.f, 6.f, 0.5f}) put(kitti, v);
  const PointCloud k = parse_float_records(kitti, "k.bin", CloudFormat::kitti_bin);
  ASSERT_EQ(k.size(), 2u);
  EXPECT_EQ(k.dropped_non_finite, 1u);
  EXPECT_EQ(k.points[1], Eigen::Vector3f(4, 5, 6));
  EXPECT_EQ(k.intensity, (std::vector<float>{0.25f, 0.5f}));
  std::string nu;
  for (float v : {1.f, 2.f, 3.f, 40.f, 17.f}) put(nu, v);
  const PointCloud n = parse_float_records(nu, "n.pcd.bin", CloudFormat::nuscenes_bin);
  EXPECT_EQ(n.ring, std::vector<int>{17});
  EXPECT_NE(error_of([&] { parse_float_records(nu, "n.bin", CloudFormat::kitti_bin); }).find("not a whole number of 16-byte"),
            std::string::npos);
  EXPECT_EQ(cloud_format_of("a/b/000001.bin"), CloudFormat::kitti_bin);
  EXPECT_EQ(cloud_format_of("x__LIDAR_TOP__1.pcd.bin"), CloudFormat::nuscenes_bin);
  EXPECT_EQ(cloud_format_of("0.PCD"), CloudFormat::pcd);
  EXPECT_EQ(cloud_format_of("scan.PLY"), CloudFormat::ply);
  EXPECT_FALSE(cloud_format_of("scan.las"));
}

TEST(PlyPoints, AsciiAndBinaryVerticesWithIntensity) {
  const std::string ascii =
      "ply\nformat ascii 1.0\ncomment written by hand\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nproperty uchar intensity\nend_header\n1 2 3 40\n4 5 6 200\nnan 0 0 7\n";
  const PointCloud a = parse_ply_points(ascii, "a.ply");
  ASSERT_EQ(a.size(), 2u);
  EXPECT_EQ(a.dropped_non_finite, 1u);
  EXPECT_EQ(a.points[1], Eigen::Vector3f(4, 5, 6));
  EXPECT_EQ(a.intensity, (std::vector<float>{40, 200}));
  // Binary little endian, doubles, no intensity, and a face (ignored: points are vertices).
  std::string binary =
      "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty double x\nproperty double y\nproperty double z\n"
      "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
  for (double v : {0.5, -1.0, 2.0, 10.0, 0.0, 0.0, 0.0, 10.0, 0.0}) binary.append(reinterpret_cast<const char*>(&v), 8);
  binary += '\x03';
  for (std::int32_t i : {0, 1, 2}) binary.append(reinterpret_cast<const char*>(&i), 4);
  const PointCloud b = parse_ply_points(binary, "b.ply");
  ASSERT_EQ(b.size(), 3u);
  EXPECT_EQ(b.points[0], Eigen::Vector3f(0.5f, -1, 2));
  EXPECT_TRUE(b.intensity.empty());
  EXPECT_NE(error_of([&] { parse_ply_points("ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nproperty float y\n"
                                            "property float z\nend_header\n", "e.ply"); }).find("no vertices"),
            std::string::npos);
  EXPECT_NE(error_of([&] { parse_ply_points(ascii, "a.ply", CloudReadOptions{1}); }).find("point limit"), std::string::npos);
  EXPECT_NE(error_of([&] { parse_ply_points(ascii.substr(0, ascii.size() - 12), "t.ply"); }).find("t.ply"), std::string::npos);
}


// The shared recordings: counts as their SOURCE.md files state them.
TEST(SharedClouds, RealSweepsRead) {
  const std::filesystem::path data = std::filesystem::path(MODELVIEW_SHARED_DIR) / "data";
  if (!std::filesystem::exists(data / "kitti-object-vis")) GTEST_SKIP() << "shared data absent";
  const PointCloud ascii = read_point_cloud((data / "lidar-camera-pjlab/manual_calib/0.pcd").string());
  EXPECT_EQ(ascii.size() + ascii.dropped_non_finite, 78238u);
  const PointCloud packed = read_point_cloud((data / "lidar-camera-pjlab/auto_calib/calib.pcd").string());
  EXPECT_EQ(packed.size() + packed.dropped_non_finite, 85546u);
  EXPECT_EQ(packed.ring.size(), packed.size());
  EXPECT_EQ(packed.time_s.size(), packed.size());
  const PointCloud kitti = read_point_cloud((data / "kitti-object-vis/training/velodyne/000001.bin").string());
  EXPECT_EQ(kitti.size(), 1924288u / 16);
  // Its rings, recovered from the storage order: 64, and on the HDL-64E's grid fewer
  // points collide than when rows come from an even beam table.
  ASSERT_EQ(kitti.ring.size(), kitti.size());
  EXPECT_EQ(std::set<int>(kitti.ring.begin(), kitti.ring.end()).size(), 64u);
  const SpinningLidar hdl64 = SpinningLidar::full_turn(SpinningLidar::even_beams(64, 2.0, -24.9), 2048);
  SphericalProjectionReport by_ring, by_elevation;
  (void)to_spherical_image(kitti, hdl64, true, &by_ring);
  (void)to_spherical_image(kitti, hdl64, false, &by_elevation);
  EXPECT_LT(by_ring.occluded, by_elevation.occluded / 2) << by_ring.occluded << " vs " << by_elevation.occluded;
  PointCloud shuffled = kitti;  // not stored laser by laser: no rings
  shuffled.ring.clear();
  std::swap(shuffled.points[10], shuffled.points[shuffled.size() / 2]);
  std::reverse(shuffled.points.begin(), shuffled.points.begin() + shuffled.size() / 3);
  EXPECT_FALSE(recover_rings_from_scan_order(shuffled, 64));
  EXPECT_TRUE(shuffled.ring.empty());
  // The KITTI sweep written here as a big-endian PLY (as CloudCompare or PCL would
  // save it) reads back point for point.
  std::string ply = "ply\nformat binary_big_endian 1.0\nelement vertex " + std::to_string(kitti.size()) +
                    "\nproperty float x\nproperty float y\nproperty float z\nproperty float intensity\nend_header\n";
  const auto put_big = [&](float f) {
    std::uint32_t u;
    std::memcpy(&u, &f, 4);
    for (int k = 3; k >= 0; --k) ply += static_cast<char>((u >> (8 * k)) & 0xff);
  };
  for (std::size_t i = 0; i < kitti.size(); ++i) {
    for (int a = 0; a < 3; ++a) put_big(kitti.points[i][a]);
    put_big(kitti.intensity[i]);
  }
  const PointCloud from_ply = parse_ply_points(ply, "000001.ply");
  ASSERT_EQ(from_ply.size(), kitti.size());
  EXPECT_EQ(from_ply.points, kitti.points);
  EXPECT_EQ(from_ply.intensity, kitti.intensity);
  for (const PointCloud* c : {&ascii, &packed, &kitti}) {
    float far = 0;
    for (const Eigen::Vector3f& p : c->points) far = std::max(far, p.norm());
    EXPECT_GT(far, 20.0f);  // a road scene, metres
    EXPECT_LT(far, 250.0f);
  }
  for (const auto& e : std::filesystem::directory_iterator(data / "nuscenes-sample")) {
    if (e.path().string().find(".pcd.bin") == std::string::npos) continue;
    const PointCloud nu = read_point_cloud(e.path().string());
    EXPECT_EQ(nu.size() * 20, std::filesystem::file_size(e.path()));
    const std::set<int> rings(nu.ring.begin(), nu.ring.end());
    EXPECT_EQ(rings.size(), 32u);  // the HDL-32E
    EXPECT_EQ(*rings.begin(), 0);
    EXPECT_EQ(*rings.rbegin(), 31);
  }
}

TEST(FloatRecords, KittiBinWriterRoundTripsWithItsRings) {
  // 64 rings stored laser by laser, each a turn in increasing azimuth: the reader
  // gets back the same float32s and the rings.
  PointCloud c;
  for (int ring = 0; ring < 64; ++ring)
    for (int k = 0; k < 90; ++k) {
      const double a = -M_PI + (k + 0.5) * 2 * M_PI / 90, e = (2.0 - ring * 0.42) * M_PI / 180, r = 10 + 0.1 * k;
      c.points.emplace_back(r * std::cos(e) * std::cos(a), r * std::cos(e) * std::sin(a), r * std::sin(e));
      c.intensity.push_back(static_cast<float>(k) / 90);
      c.ring.push_back(ring);
    }
  const std::string bytes = format_kitti_bin(c);
  ASSERT_EQ(bytes.size(), c.size() * 16);
  const std::string path = (std::filesystem::temp_directory_path() / ("mv_bin_" + std::to_string(::getpid()) + ".bin")).string();
  write_kitti_bin(path, c);
  const PointCloud back = read_point_cloud(path);
  std::filesystem::remove(path);
  ASSERT_EQ(back.size(), c.size());
  for (std::size_t i = 0; i < c.size(); ++i) {
    ASSERT_EQ(back.points[i], c.points[i]) << i;
    ASSERT_EQ(back.intensity[i], c.intensity[i]) << i;
  }
  EXPECT_EQ(back.ring, c.ring);
  PointCloud bare;  // no intensities: reflectance 0
  bare.points = {Eigen::Vector3f(1, 2, 3)};
  const PointCloud one = parse_float_records(format_kitti_bin(bare), "one", CloudFormat::kitti_bin);
  EXPECT_EQ(one.points[0], Eigen::Vector3f(1, 2, 3));
  EXPECT_EQ(one.intensity[0], 0.0f);
  bare.intensity = {1, 2};  // wrong length
  EXPECT_THROW(format_kitti_bin(bare), InputError);
}

}  // namespace
}  // namespace mv
