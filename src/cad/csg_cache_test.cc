// The on-disk entries of evaluated regions (cad/csg_cache.h): a round trip keeps every
// field, and any damage (every truncation, a wrong key) reads as a miss.
#include "cad/csg_cache.h"

#include <gtest/gtest.h>

#include <string>

namespace mv::brlcad {
namespace {

std::vector<RegionMesh> sample() {
  std::vector<RegionMesh> regions(2);
  regions[0].name = "hull.r";
  regions[0].path = "vehicle/hull.r";
  regions[0].mesh.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  regions[0].mesh.triangles = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  regions[0].triangles_tessellated = 12;
  regions[0].booleans = 2;
  regions[0].booleans_skipped = 1;
  regions[1].name = "stuck.r";
  regions[1].failure = "its booleans did not finish within 10 s";
  regions[1].booleans_failed = 3;
  regions[1].closed = false;
  return regions;
}

TEST(CsgCache, RoundTripAndDamage) {
  CsgReport report;
  report.regions = 2;
  report.booleans = 2;
  report.triangles = 4;
  report.abandoned = {"stuck.r: its booleans did not finish within 10 s"};
  const std::string key = csg_cache_key("file bytes", {"vehicle"}, CsgOptions{});
  const std::string bytes = encode_cached_object(key, sample(), report);
  const auto back = decode_cached_object(bytes, key, nullptr);
  ASSERT_TRUE(back);
  ASSERT_EQ(back->regions.size(), 2u);
  const std::vector<RegionMesh> want = sample();
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(back->regions[i].name, want[i].name);
    EXPECT_EQ(back->regions[i].path, want[i].path);
    EXPECT_EQ(back->regions[i].failure, want[i].failure);
    EXPECT_EQ(back->regions[i].mesh.positions, want[i].mesh.positions);
    EXPECT_EQ(back->regions[i].mesh.triangles, want[i].mesh.triangles);
    EXPECT_EQ(back->regions[i].triangles_tessellated, want[i].triangles_tessellated);
    EXPECT_EQ(back->regions[i].booleans, want[i].booleans);
    EXPECT_EQ(back->regions[i].booleans_skipped, want[i].booleans_skipped);
    EXPECT_EQ(back->regions[i].booleans_failed, want[i].booleans_failed);
    EXPECT_EQ(back->regions[i].closed, want[i].closed);
  }
  EXPECT_EQ(back->report.regions, 2u);
  EXPECT_EQ(back->report.triangles, 4u);
  EXPECT_EQ(back->report.abandoned, report.abandoned);
  EXPECT_EQ(back->report.abandoned_regions, 1u);

  for (std::size_t n = 0; n < bytes.size(); ++n) EXPECT_FALSE(decode_cached_object(bytes.substr(0, n), key, nullptr)) << n;
  EXPECT_FALSE(decode_cached_object(bytes + "x", key, nullptr));
  EXPECT_FALSE(decode_cached_object(bytes, csg_cache_key("other bytes", {"vehicle"}, CsgOptions{}), nullptr));
  std::string bad_index = bytes;  // a triangle naming a vertex past the end
  const std::size_t at = bad_index.find(std::string("\x02\x00\x00\x00\x01\x00\x00\x00", 8));
  ASSERT_NE(at, std::string::npos);
  bad_index[at] = 9;
  EXPECT_FALSE(decode_cached_object(bad_index, key, nullptr));
  // Values encode never writes (a fuzzer's find): region 0's `closed` flag as 2.
  const std::size_t closed_at = 7 + (8 + key.size()) + 8 + (8 + 6) + (8 + 14) + 8 + 4 * 8;
  std::string two = bytes;
  ASSERT_EQ(two[closed_at], 1);
  two[closed_at] = 2;
  EXPECT_FALSE(decode_cached_object(two, key, nullptr));
}

TEST(CsgCache, KeysDifferInEveryOptionThatChangesTheResult) {
  const CsgOptions base;
  const std::string k = csg_cache_key("bytes", {"all"}, base);
  EXPECT_EQ(k, csg_cache_key("bytes", {"all"}, base));
  EXPECT_NE(k, csg_cache_key("bytez", {"all"}, base));
  EXPECT_NE(k, csg_cache_key("bytes", {"cab"}, base));
  EXPECT_NE(k, csg_cache_key("bytes", {"all", "cab"}, base));
  EXPECT_NE(csg_cache_key("bytes", {"a", "b"}, base), csg_cache_key("bytes", {"a b"}, base));
  CsgOptions o = base;
  o.tolerance.relative = 0.001;
  EXPECT_NE(k, csg_cache_key("bytes", {"all"}, o));
  o = base;
  o.tolerance.absolute_mm = 0.5;
  EXPECT_NE(k, csg_cache_key("bytes", {"all"}, o));
  o = base;
  o.region_seconds = 2 * base.region_seconds;
  EXPECT_NE(k, csg_cache_key("bytes", {"all"}, o));
}

}  // namespace
}  // namespace mv::brlcad
