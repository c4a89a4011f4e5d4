#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <cstring>
#include <map>
#include <opencv2/imgproc.hpp>

#include "geometry/error.h"
#include "testing/brute_force_ray.h"
#include "testing/projected_silhouette.h"
#include "geometry/fort_carson.h"
#include "model/builtin.h"
#include "model/import.h"
#include "raycast/ray_scene.h"
#include "sim/random.h"
#include "sim/simulate.h"
#include "sim/sun.h"
#include "sim/terrain.h"

namespace mv {
namespace {

constexpr double kFt = fort_carson::kMetresPerFoot;

// ---------------------------------------------------------------- helpers

// A closed box model (one surface) built through the BREP importer.
Model box_model(const Eigen::Vector3d& size, const Material& material = {}) {
  std::vector<Eigen::Vector3d> p;
  for (int i = 0; i < 8; ++i)
    p.emplace_back((i & 1 ? 0.5 : -0.5) * size.x(), (i & 2 ? 0.5 : -0.5) * size.y(), (i & 4 ? 0.5 : -0.5) * size.z());
  const int quads[6][4] = {{0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}};
  std::vector<std::array<int, 3>> tris;
  for (const auto& q : quads) {
    tris.push_back({q[0], q[1], q[2]});
    tris.push_back({q[0], q[2], q[3]});
  }
  Model m = build_brep("box", p, tris, std::vector<int>(tris.size(), 0), {Surface{"hull", material}});
  recentre(m);
  return m;
}

// The model's silhouette in a sensor: pixel centres inside any projected triangle
// (edge functions), computed with geometry/pinhole project() only.
cv::Mat projected_silhouette(const Model& m, const Rigid3& world_from_model, const Pinhole& k,
                             const Rigid3& sensor_from_world) {
  return testing_rays::projected_silhouette(m, world_from_model, k.width, k.height,
                                            [&](const Eigen::Vector3d& w) { return project(k, sensor_from_world * w); });
}

bool same_bytes(const cv::Mat& a, const cv::Mat& b) {
  return a.type() == b.type() && a.size() == b.size() && a.isContinuous() && b.isContinuous() &&
         std::memcmp(a.data, b.data, a.total() * a.elemSize()) == 0;
}

bool same_range(const RangeImage& a, const RangeImage& b) {
  return a.width == b.width && a.height == b.height &&
         std::memcmp(a.range_m.data(), b.range_m.data(), a.range_m.size() * sizeof(float)) == 0;
}

// One noon frame per built-in vehicle at the Fort Carson preset, rendered once.
struct Cached {
  Model model;
  SimFrame frame;
};
const Cached& noon_frame(const std::string& vehicle) {
  static std::map<std::string, Cached> cache;
  auto it = cache.find(vehicle);
  if (it == cache.end()) {
    SimOptions o;
    o.seed = 11;
    o.vehicles[0].builtin = vehicle;
    o.time_hours = 12;
    Cached c;
    c.model = builtin_model(vehicle);
    c.frame = simulate_frame(o, {c.model});
    it = cache.emplace(vehicle, std::move(c)).first;
  }
  return it->second;
}

class EachVehicle : public ::testing::TestWithParam<std::string> {};
INSTANTIATE_TEST_SUITE_P(Builtins, EachVehicle, ::testing::Values("apc", "tank", "truck"));

// ---------------------------------------------------------------- randomness, sun, terrain

TEST(Random, NormalVariatesHaveUnitVarianceAndAreKeyed) {
  double sum = 0, sum2 = 0, fsum = 0, fsum2 = 0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double x = sim::standard_normal(sim::hash_key(3, sim::Stream::range_noise, i));
    const double y = sim::fast_normal(sim::hash_key(3, sim::Stream::color_noise, i));
    sum += x, sum2 += x * x, fsum += y, fsum2 += y * y;
  }
  // Standard error of the mean is 1/sqrt(n) = 0.0022; of the variance about 0.0032.
  EXPECT_NEAR(sum / n, 0, 0.01);
  EXPECT_NEAR(sum2 / n, 1, 0.015);
  EXPECT_NEAR(fsum / n, 0, 0.01);
  EXPECT_NEAR(fsum2 / n, 1, 0.015);
  EXPECT_EQ(sim::hash_key(1, sim::Stream::clutter, 5, 2), sim::hash_key(1, sim::Stream::clutter, 5, 2));
  EXPECT_NE(sim::hash_key(1, sim::Stream::clutter, 5, 2), sim::hash_key(2, sim::Stream::clutter, 5, 2));
}

TEST(Sun, NoonElevationIsNinetyMinusLatitudePlusDeclination) {
  // 15 November: declination = -23.44 cos(2 pi (319 + 10) / 365) deg = -18.7 deg.
  const double decl = -23.44 * std::cos(2 * M_PI * 329 / 365.0);
  const Sun s = sun_position(12.0, 319, 38.7 * M_PI / 180);
  EXPECT_NEAR(s.elevation_rad * 180 / M_PI, 90 - 38.7 + decl, 1e-9);
  EXPECT_NEAR(s.azimuth_rad, M_PI, 1e-9);  // due south at noon
  EXPECT_NEAR(s.direction_in_site.x(), 0, 1e-12);
  EXPECT_GT(s.direction_in_site.z(), 0);  // +z is south
}

TEST(Sun, RisesInTheEastAtSixOnTheEquinoxAndIsDownAtMidnight) {
  // Day 80 (21 March): declination -23.44 cos(2 pi 90 / 365) = -0.29 deg, so at 06:00
  // (hour angle -90 deg) the sun is on the horizon due east, within the declination.
  const Sun s = sun_position(6.0, 80, 38.7 * M_PI / 180);
  EXPECT_NEAR(s.elevation_rad, 0, 0.01);
  EXPECT_NEAR(s.azimuth_rad, M_PI / 2, 0.01);
  EXPECT_FALSE(sun_position(0.0, 319, 38.7 * M_PI / 180).is_up());
}

TEST(Terrain, HeightLiesOnTheMeshAndPatchesAreLevel) {
  TerrainOptions to;
  to.half_size_m = 100;
  to.spacing_m = 2.5;
  FlatPatch patch;
  patch.centre_xz = {10, -20};
  patch.radius_m = 5;
  const Terrain t(5, to, {patch});
  std::vector<TriangleMesh> meshes;
  meshes.push_back(t.mesh(Rigid3::identity()));
  const RayScene scene(std::move(meshes));
  sim::CounterRng rng(9, sim::Stream::dataset);
  double lo = 1e9, hi = -1e9;
  for (int i = 0; i < 500; ++i) {
    const double x = rng.uniform(-95, 95), z = rng.uniform(-95, 95);
    Ray down;
    down.origin = {x, 50, z};
    down.direction = {0, -1, 0};
    const auto h = scene.intersect(down);
    ASSERT_TRUE(h);
    EXPECT_NEAR(h->point.y(), t.height(x, z), 1e-4);  // the mesh and height() agree
    EXPECT_GT(h->normal.y(), 0.9);                     // gentle ground, counter-clockwise from above
    EXPECT_GT(t.normal(x, z).y(), 0.9);
    lo = std::min(lo, t.height(x, z));
    hi = std::max(hi, t.height(x, z));
  }
  EXPECT_LT(hi - lo, 2 * 1.5 * 0.96 + 1e-9);  // octave amplitudes sum to 0.96 relief each way
  EXPECT_GT(hi - lo, 0.1);                    // but it is not flat
  // Inside the patch the ground is level at 0 (the first patch defines height 0).
  // (Cells straddling the rim blend, so check within radius - one cell diagonal.)
  for (double r : {0.0, 0.8, 5 - 2.5 * std::sqrt(2.0)})
    for (double a : {0.0, 1.0, 2.0, 4.0}) EXPECT_NEAR(t.height(10 + r * std::cos(a), -20 + r * std::sin(a)), 0, 1e-5);
}

TEST(Terrain, HasAllThreeSurfaceTypes) {
  const Terrain t(2, TerrainOptions{}, {});
  std::map<TerrainType, int> seen;
  for (int i = -300; i <= 300; i += 4)
    for (int j = -300; j <= 300; j += 4) ++seen[t.type(i, j)];
  EXPECT_GT(seen[TerrainType::grass], 1000);
  EXPECT_GT(seen[TerrainType::dirt], 300);
  EXPECT_GT(seen[TerrainType::gravel], 30);
}

// ---------------------------------------------------------------- options

TEST(SimOptions, BadValuesThrowInputErrorNamingTheOption) {
  auto key_of = [](const SimOptions& o) -> std::string {
    try {
      validate(o);
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), "<simulate>");
      return e.key();
    }
    return "";
  };
  SimOptions o;
  EXPECT_EQ(key_of(o), "");
  o.vehicles[0].builtin = "hovercraft";
  EXPECT_EQ(key_of(o), "vehicles[0].builtin");
  o = {};
  o.range_m = 1074 * kFt + 0.1;  // just beyond the LADAR's 1074 ft
  EXPECT_EQ(key_of(o), "range");
  o.range_m = 1074 * kFt - 0.1;
  o.terrain.half_size_m = 400;
  EXPECT_EQ(key_of(o), "");
  o = {};
  o.vehicles[0].height_above_ground_m = -0.5;
  EXPECT_EQ(key_of(o), "vehicles[0].height_above_ground");
  o = {};
  o.time_hours = 24;
  EXPECT_EQ(key_of(o), "time");
  o = {};
  o.thermal_bits = 12;
  EXPECT_EQ(key_of(o), "thermal_bits");
  o = {};
  o.vehicles.clear();
  EXPECT_EQ(key_of(o), "vehicles");
}

TEST(SimOptions, UnreadableModelFileIsAnInputErrorForThatFile) {
  SimOptions o;
  o.vehicles[0].model_path = "/nonexistent/vehicle.obj";
  try {
    load_vehicle_models(o);
    FAIL() << "loaded a missing model";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "/nonexistent/vehicle.obj");
  }
}

TEST(SimOptions, RangeTooShortForTheVehicleIsRejected) {
  SimOptions o;
  o.range_m = 5;
  EXPECT_THROW(simulate_frame(o, {box_model({8, 3, 4})}), InputError);
}

TEST(SimOptions, DatasetFramesVaryWithinFortCarsonRanges) {
  SimOptions base;
  std::map<std::string, int> vehicles;
  for (int i = 0; i < 30; ++i) {
    const SimOptions o = dataset_frame_options(base, i);
    EXPECT_NO_THROW(validate(o));
    EXPECT_GE(o.range_m, 80);
    EXPECT_LE(o.range_m, 150);
    EXPECT_GE(o.time_hours, 7);
    EXPECT_LE(o.time_hours, 17);
    ++vehicles[o.vehicles[0].builtin];
    EXPECT_EQ(o.seed, dataset_frame_options(base, i).seed);
    if (i > 0) {
      EXPECT_NE(o.seed, dataset_frame_options(base, i - 1).seed);
    }
  }
  EXPECT_EQ(vehicles.size(), builtin_model_names().size());
  EXPECT_THROW(dataset_frame_options(base, -1), InputError);
}

// ---------------------------------------------------------------- frames against truth

TEST_P(EachVehicle, ProjectedModelCentreLandsInEveryObjectMask) {
  const SimFrame& f = noon_frame(GetParam()).frame;
  for (const auto& [idx, mask] : {std::pair{f.color_sensor, f.color.mask}, std::pair{f.thermal_sensor, f.thermal.mask},
                                  std::pair{f.range_sensor, f.range.mask}}) {
    const RigSensor& s = f.rig.sensor(idx);
    const auto c = project(s.pinhole(), f.rig.sensor_from_world(idx) * f.world_from_model[0].translation);
    ASSERT_TRUE(c) << s.name;
    ASSERT_TRUE(s.pinhole().contains(*c)) << s.name;
    EXPECT_EQ(mask.at<std::uint8_t>(static_cast<int>(std::lround(c->y())), static_cast<int>(std::lround(c->x()))), 1)
        << s.name;
    EXPECT_EQ(mask.cols, s.pinhole().width);
    EXPECT_EQ(mask.rows, s.pinhole().height);
  }
}

TEST_P(EachVehicle, LadarRangeOnTargetMatchesTrueRangeWithinThreeSigma) {
  const Cached& c = noon_frame(GetParam());
  const SimFrame& f = c.frame;
  const RigSensor& s = f.rig.sensor(f.range_sensor);
  const Rigid3 world_from_ladar = f.rig.sensor_from_world(f.range_sensor).inverse();
  int on_target = 0, within = 0;
  for (int v = 0; v < s.pinhole().height; ++v)
    for (int u = 0; u < s.pinhole().width; ++u) {
      if (f.range.mask.at<std::uint8_t>(v, u) != 1 || !f.range.measured.has_return(u, v)) continue;
      ++on_target;
      // True range, by hand: the nearest model hit over the pixel's 3 x 3 footprint rays
      // (render.h: the first return). On-target pixels' first return is the vehicle.
      std::optional<double> truth;
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) {
          const Eigen::Vector2d px(u + (b + 0.5) / 3 - 0.5, v + (a + 0.5) / 3 - 0.5);
          const Eigen::Vector3d d = world_from_ladar.rotate(pixel_to_ray(s.pinhole(), px));
          const auto r = testing_rays::brute_force_range(c.model, f.world_from_model[0], world_from_ladar.translation, d);
          if (r && (!truth || *r < *truth)) truth = r;
        }
      if (truth && std::abs(f.range.measured.at(u, v) - *truth) <= 3 * fort_carson::kLadarSigmaFt * kFt) ++within;
      // The frame's own truth is the noise-free version of the same.
      if (truth) {
        EXPECT_NEAR(f.range.truth.at(u, v), *truth, 2e-3);
      }
    }
  EXPECT_GT(on_target, 80);  // a 5-8 m vehicle at 100 m covers ~20 x 10 LADAR pixels
  EXPECT_GE(within, 0.99 * on_target) << within << " of " << on_target;
}

TEST_P(EachVehicle, ColorMaskAgreesWithProjectedSilhouette) {
  const Cached& c = noon_frame(GetParam());
  const SimFrame& f = c.frame;
  const RigSensor& s = f.rig.sensor(f.color_sensor);
  const cv::Mat sil = projected_silhouette(c.model, f.world_from_model[0], s.pinhole(), f.rig.sensor_from_world(f.color_sensor));
  const cv::Mat mask = f.color.mask == 1;
  const double inter = cv::countNonZero(mask & (sil == 1)), uni = cv::countNonZero(mask | (sil == 1));
  EXPECT_GT(uni, 500);
  EXPECT_GE(inter / uni, 0.95);
}

TEST_P(EachVehicle, VehicleIsHotterThanItsSurroundingsInFlirAtNoon) {
  const SimFrame& f = noon_frame(GetParam()).frame;
  const cv::Mat target = f.thermal.mask == 1;
  cv::Mat grown;
  cv::dilate(target, grown, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(13, 13)));
  const cv::Mat ring = grown & ~target;
  const double inside = cv::mean(f.thermal.image, target)[0], around = cv::mean(f.thermal.image, ring)[0];
  EXPECT_GT(cv::countNonZero(target), 100);
  // Sunlit ground is bright at noon too (as in real daytime FLIR), so the margin is
  // modest: 20 grey levels is 40x the noise (NETD 0.08 K is ~0.5 level here).
  EXPECT_GT(inside, around + 20) << "vehicle " << inside << " vs surroundings " << around;
  // And in apparent temperature before gain: at least 4 K warmer on average.
  EXPECT_GT(cv::mean(f.thermal.kelvin, target)[0], cv::mean(f.thermal.kelvin, ring)[0] + 4);
}

TEST(SimFrame, SameSeedGivesByteIdenticalFramesOnAnyThreadCount) {
  SimOptions o;
  o.seed = 77;
  o.time_hours = 9.5;
  const auto models = load_vehicle_models(o);
  const SimFrame a = simulate_frame(o, models);
  SimFrame b;
  {
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    b = simulate_frame(o, models);
  }
  EXPECT_TRUE(same_bytes(a.color.rgb, b.color.rgb));
  EXPECT_TRUE(same_bytes(a.color.mask, b.color.mask));
  EXPECT_TRUE(same_bytes(a.thermal.image, b.thermal.image));
  EXPECT_TRUE(same_bytes(a.thermal.mask, b.thermal.mask));
  EXPECT_TRUE(same_bytes(a.range.raw, b.range.raw));
  EXPECT_TRUE(same_bytes(a.range.mask, b.range.mask));
  EXPECT_TRUE(same_range(a.range.truth, b.range.truth));
  o.seed = 78;
  const SimFrame c = simulate_frame(o, models);
  EXPECT_FALSE(same_bytes(a.color.rgb, c.color.rgb));
  EXPECT_FALSE(same_bytes(a.range.raw, c.range.raw));
}

TEST(SimFrame, LadarNoiseDropoutsAndEncodingFollowTheSensorModel) {
  SimOptions o;
  o.seed = 5;
  o.ladar_dropout = 0.01;
  const SimFrame f = simulate_frame(o);
  const RangeRender& r = f.range;
  double sum = 0, sum2 = 0;
  int returns = 0, dropped = 0, truths = 0;
  for (int v = 0; v < r.truth.height; ++v)
    for (int u = 0; u < r.truth.width; ++u) {
      const std::uint16_t raw = r.raw.at<std::uint16_t>(v, u);
      if (!r.truth.has_return(u, v)) {
        EXPECT_EQ(raw, 0);  // nothing within 1074 ft: no return
        continue;
      }
      ++truths;
      EXPECT_LE(r.truth.at(u, v), 1074 * kFt);
      if (raw == 0) {
        ++dropped;
        continue;
      }
      ++returns;
      // Paper §3.2: range_ft = raw x 1074 / 4095.
      EXPECT_NEAR(r.measured.at(u, v), raw * 1074.0 / 4095.0 * kFt, 1e-4);
      const double e = r.measured.at(u, v) - r.truth.at(u, v);
      sum += e, sum2 += e * e;
    }
  ASSERT_GT(returns, 2000);
  const double mean = sum / returns, sd = std::sqrt(sum2 / returns - mean * mean);
  // sigma = 1 ft plus quantisation (0.262 ft steps: +0.0057 ft^2); 2-3% sampling error.
  EXPECT_NEAR(sd, std::sqrt(1 + 0.2623 * 0.2623 / 12) * kFt, 0.06 * kFt);
  EXPECT_NEAR(mean, 0, 0.06 * kFt);
  EXPECT_NEAR(static_cast<double>(dropped) / truths, 0.01, 0.006);
  // The sky above the tree line gives no returns at all in some pixels of the top row
  // or beyond 1074 ft; every pixel is accounted for.
  EXPECT_LT(truths, r.truth.width * r.truth.height);
}

TEST(SimFrame, RigAndVehiclesStandWhereTheOptionsSay) {
  SimOptions o;
  o.seed = 3;
  o.range_m = 120;
  o.mast_height_m = 2.8;
  SimVehicle second;
  second.builtin = "truck";
  second.x_m = 15;
  second.z_m = -30;
  second.heading_rad = 1.0;
  o.vehicles.push_back(second);
  const auto models = load_vehicle_models(o);
  const SimWorld w = build_world(o, models);
  // The colour camera is the platform origin: range_m from the vehicle centre (W origin).
  const Eigen::Vector3d cam_w = w.rig.platform_from_world().inverse().translation;
  EXPECT_NEAR(cam_w.norm(), 120, 1e-9);
  const Eigen::Vector3d cam_s = w.site_from_world * cam_w;
  EXPECT_NEAR(cam_s.y() - w.terrain->height(cam_s.x(), cam_s.z()), 2.8, 0.01);
  // The line of sight points along the compass bearing (site: north = -z, east = +x).
  const Eigen::Vector3d los = w.site_from_world.rotate(-cam_w);
  EXPECT_NEAR(std::atan2(los.x(), -los.z()), o.bearing_rad, 1e-9);
  // Every vehicle's lowest vertex rests on the ground.
  for (std::size_t i = 0; i < models.size(); ++i) {
    double lowest = 1e9;
    Eigen::Vector3d at = Eigen::Vector3d::Zero();
    for (const auto& v : models[i].vertices) {
      const Eigen::Vector3d p = w.site_from_world * (w.world_from_model[i] * v);
      if (p.y() < lowest) lowest = p.y(), at = p;
    }
    EXPECT_NEAR(lowest - w.terrain->height(at.x(), at.z()), 0, 1e-6) << i;
  }
  // The rig is Fort Carson's, with its XY offsets.
  const Rig fc = fort_carson_rig();
  for (std::size_t i = 0; i < fc.sensors().size(); ++i) EXPECT_TRUE(w.rig.xy_offset(i).isApprox(fc.xy_offset(i)));
  // The second vehicle appears in the colour mask with id 2.
  const SimFrame f = render_frame(w, o, models);
  EXPECT_GT(cv::countNonZero(f.color.mask == 2), 100);
}

TEST(SimFrame, SunlitGroundIsBrighterThanGroundInTheVehicleShadow) {
  // Flat bare world, a tall box, the sun at 15:00 from the south-west: the box's shadow
  // falls north-east of it. Compare ground pixels in and out of that shadow.
  SimOptions o;
  o.terrain.relief_m = 0;
  o.clutter.trees = o.clutter.bushes = o.clutter.rocks = 0;
  o.clutter.tree_line = false;
  o.time_hours = 15;
  o.bearing_rad = 0;  // looking north: the shadow falls away from the camera, to the right
  o.range_m = 40;
  o.color_noise_dn = 0;
  Material grey;
  grey.albedo = {0.3, 0.3, 0.3};
  const Model tower = box_model({2, 6, 2}, grey);
  const SimWorld w = build_world(o, {tower});
  const SimFrame f = render_frame(w, o, {tower});
  const Eigen::Vector3d sun = w.sun.direction_in_site;
  ASSERT_GT(sun.y(), 0.1);
  // A ground point 2 m beyond the box's far top edge along the shadow direction, and a
  // lit point as far to the other side.
  const Eigen::Vector3d shadow_dir = Eigen::Vector3d(-sun.x(), 0, -sun.z()).normalized();
  const Rigid3 world_from_site = w.site_from_world.inverse();
  const Pinhole& k = f.rig.sensor(f.color_sensor).pinhole();
  const Rigid3 cam = f.rig.sensor_from_world(f.color_sensor);
  auto pixel_at = [&](const Eigen::Vector3d& p_site) {
    const auto q = project(k, cam * (world_from_site * p_site));
    EXPECT_TRUE(q && k.contains(*q));
    return f.color.rgb.at<cv::Vec3b>(static_cast<int>(std::lround(q->y())), static_cast<int>(std::lround(q->x())));
  };
  const Eigen::Vector3d base(0, 0, 0);
  const cv::Vec3b dark = pixel_at(base + 3.0 * shadow_dir);
  const cv::Vec3b lit = pixel_at(base - 6.0 * shadow_dir + Eigen::Vector3d(0, 0, 0) + 5.0 * shadow_dir.cross(Eigen::Vector3d::UnitY()));
  EXPECT_LT(dark[1] + 20, lit[1]) << int(dark[1]) << " vs " << int(lit[1]);
}

}  // namespace
}  // namespace mv
