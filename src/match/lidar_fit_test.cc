// Fitting a model to lidar points: on points cast here from a lidar at a known pose
// (the truth), with a ground plane under the vehicle, the fit recovers the pose from
// starts a metre and 12 degrees off, and the error terms behave as the header says.
#include "match/lidar_fit.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <random>

#include "geometry/error.h"
#include "model/builtin.h"
#include "model/import.h"
#include "predict/features.h"
#include "raycast/ray_scene.h"

#include <opencv2/imgproc.hpp>

namespace mv {
namespace {

// A lidar at the origin, 1.7 m above flat ground (world y = 0), beams every 0.2 deg
// over +-20 deg of azimuth around the vehicle and -15..+2 deg elevation; the vehicle
// (its box's bottom on the ground) at `truth`. Returns the points, noise-free or with
// Gaussian range noise of `sigma_m`.
std::vector<Eigen::Vector3f> cast_sweep(const Model& model, const Rigid3& truth, double sigma_m, unsigned seed) {
  TriangleMesh ground;
  ground.vertices = {{-200, 0, -200}, {200, 0, -200}, {200, 0, 200}, {-200, 0, 200}};
  ground.triangles = {{0, 2, 1}, {0, 3, 2}};
  const RayScene scene({mesh_from_model(model, truth, 1), ground});
  const Eigen::Vector3d lidar(0, 1.7, 0);
  const Eigen::Vector3d to = truth.translation - lidar;
  const double az0 = std::atan2(to.z(), to.x());
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0, sigma_m);
  std::vector<Eigen::Vector3f> out;
  for (double el = -15; el <= 2; el += 0.4)
    for (double az = -20; az <= 20; az += 0.2) {
      const double a = az0 + az * M_PI / 180, e = el * M_PI / 180;
      Ray r;
      r.origin = lidar;
      r.direction = Eigen::Vector3d(std::cos(e) * std::cos(a), std::sin(e), std::cos(e) * std::sin(a));
      const auto hit = scene.intersect(r);
      if (!hit || hit->t > 120) continue;
      out.push_back((lidar + (hit->t + (sigma_m > 0 ? noise(rng) : 0)) * r.direction).cast<float>());
    }
  return out;
}

Rigid3 standing(const Model& m, double x, double z, double heading) {
  // The model's box bottom on y = 0.
  return Rigid3(Eigen::Quaterniond(Eigen::AngleAxisd(heading, Eigen::Vector3d::UnitY())), Eigen::Vector3d(x, -m.bbox_min().y(), z));
}

double heading_of(const Rigid3& p) {
  const Eigen::Vector3d nose = p.rotation * Eigen::Vector3d::UnitX();
  return std::atan2(-nose.z(), nose.x());  // about +y: x towards -z
}

TEST(LidarFit, ErrorIsLowAtTheTruthAndTheRegionDropsTheGround) {
  const Model apc = builtin_model("apc");
  const Rigid3 truth = standing(apc, 25, 4, 0.5);
  const std::vector<Eigen::Vector3f> sweep = cast_sweep(apc, truth, 0, 1);
  const LidarFitOptions o;
  const std::vector<Eigen::Vector3d> region = lidar_region(apc, truth, sweep, o);
  ASSERT_GT(region.size(), 200u);
  for (const Eigen::Vector3d& p : region) EXPECT_GE(p.y(), o.ground_clearance_m - 1e-9);
  int counted = 0;
  const double at_truth = lidar_fit_error(apc, truth, region, {0, 1.7, 0}, o, &counted);
  EXPECT_LT(at_truth, 0.03);  // the surface is sampled every 5 cm: s within 3.5 cm of the true distance
  EXPECT_GT(counted, 200);
  // Half a metre off: the lidar sees through where the model would be, and vehicle
  // where it is not.
  const Rigid3 off(truth.rotation, truth.translation + Eigen::Vector3d(0, 0, 0.5));
  EXPECT_GT(lidar_fit_error(apc, off, region, {0, 1.7, 0}, o), 0.2);
  // Nothing in the region: E = 1.
  EXPECT_EQ(lidar_fit_error(apc, truth, {}, {0, 1.7, 0}, o), 1.0);
  LidarFitOptions bad;
  bad.tau_m = 0;
  EXPECT_THROW(bad.validate(), InputError);
}

TEST(LidarFit, RecoversThePoseFromStartsAMetreAndTwelveDegreesOff) {
  for (const char* name : {"apc", "truck"}) {
    SCOPED_TRACE(name);
    const Model m = builtin_model(name);
    const Rigid3 truth = standing(m, 20, -3, -0.7);
    const std::vector<Eigen::Vector3f> sweep = cast_sweep(m, truth, 0.02, 7);
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> u(-1, 1);
    for (int k = 0; k < 4; ++k) {
      const Rigid3 start = standing(m, 20 + u(rng), -3 + u(rng), -0.7 + 0.21 * u(rng));
      LidarFitOptions o;
      o.rival_headings = {};  // the fit alone
      const LidarFitResult r = fit_model_to_lidar(m, start, sweep, {0, 1.7, 0}, o);
      EXPECT_LT(r.error, r.start_error);
      const Eigen::Vector3d d = r.world_from_model.translation - truth.translation;
      EXPECT_LT(std::hypot(d.x(), d.z()), 0.05) << "start " << k << ": " << d.transpose();
      EXPECT_LT(std::abs(std::remainder(heading_of(r.world_from_model) - heading_of(truth), 2 * M_PI)), 0.5 * M_PI / 180)
          << "start " << k;
    }
  }
}

// The confidence's sigmas against the scatter of the fits themselves: the same vehicle
// fitted to 16 sweeps that differ only in their range noise (0.15 m), each from the
// truth; the reported 1-sigma of x, z and heading (median over the fits) must lie within
// a factor 2 of the standard deviation of the fits' errors. Fewer points (a farther
// vehicle) must give larger sigmas, and a start far from every point no match.
TEST(LidarFit, ConfidenceSigmasMatchTheScatterOfFitsToNoisySweeps) {
  const Model m = builtin_model("apc");
  std::array<double, 2> median_sigma_xz{};
  for (int far = 0; far < 2; ++far) {
    SCOPED_TRACE(far ? "60 m" : "30 m");
    const Rigid3 truth = standing(m, far ? 60 : 30, -3, -0.7);
    std::vector<double> ex, ez, eh, sx, sz, sh;
    for (unsigned seed = 1; seed <= 16; ++seed) {
      const std::vector<Eigen::Vector3f> sweep = cast_sweep(m, truth, 0.15, seed);
      LidarFitOptions o;
      o.rival_headings = {};  // the sigmas alone; rivals below
      const LidarFitResult r = fit_model_to_lidar(m, truth, sweep, {0, 1.7, 0}, o);
      ex.push_back(r.world_from_model.translation.x() - truth.translation.x());
      ez.push_back(r.world_from_model.translation.z() - truth.translation.z());
      eh.push_back(std::remainder(heading_of(r.world_from_model) - heading_of(truth), 2 * M_PI) * 180 / M_PI);
      sx.push_back(r.confidence.sigma[0]), sz.push_back(r.confidence.sigma[2]), sh.push_back(r.confidence.sigma[3]);
      EXPECT_EQ(r.confidence.verdict, MatchVerdict::matched) << r.confidence.reason;
    }
    const auto spread = [](const std::vector<double>& v) {
      double mean = 0, sq = 0;
      for (double x : v) mean += x;
      mean /= v.size();
      for (double x : v) sq += (x - mean) * (x - mean);
      return std::sqrt(sq / (v.size() - 1));
    };
    const auto median = [](std::vector<double> v) {
      std::sort(v.begin(), v.end());
      return 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
    };
    const std::array<std::pair<double, double>, 3> pairs = {
        std::pair{median(sx), spread(ex)}, std::pair{median(sz), spread(ez)}, std::pair{median(sh), spread(eh)}};
    for (const auto& [sigma, scatter] : pairs) {
      EXPECT_GT(sigma, 0.5 * scatter) << "sigma " << sigma << " scatter " << scatter;
      EXPECT_LT(sigma, 2.0 * scatter) << "sigma " << sigma << " scatter " << scatter;
    }
    median_sigma_xz[static_cast<std::size_t>(far)] = std::max(median(sx), median(sz));
  }
  EXPECT_GT(median_sigma_xz[1], median_sigma_xz[0]);
  // A model whose two ends look alike to the lidar (a box of the APC's size, seen from
  // its side) fits as well turned half a turn: the rival makes the heading ambiguous.
  {
    const Eigen::Vector3d lo = m.bbox_min(), hi = m.bbox_max();
    std::vector<Eigen::Vector3d> v;
    for (int i = 0; i < 8; ++i) v.emplace_back(i & 1 ? hi.x() : lo.x(), i & 2 ? hi.y() : lo.y(), i & 4 ? hi.z() : lo.z());
    // Outward (counter-clockwise from outside) faces: -x, +x, -y, +y, -z, +z.
    const std::vector<std::array<int, 3>> t = {{0, 4, 6}, {0, 6, 2}, {1, 3, 7}, {1, 7, 5}, {0, 1, 5}, {0, 5, 4},
                                               {2, 6, 7}, {2, 7, 3}, {0, 2, 3}, {0, 3, 1}, {4, 5, 7}, {4, 7, 6}};
    const Model box = build_brep("box", v, t, std::vector<int>(t.size(), 0), {Surface{}});
    const Rigid3 side = standing(box, 30, -3, -M_PI / 2);  // its long axis across the line of sight
    const LidarFitResult r = fit_model_to_lidar(box, side, cast_sweep(box, side, 0.02, 3), {0, 1.7, 0});
    EXPECT_EQ(r.confidence.verdict, MatchVerdict::ambiguous) << r.confidence.reason;
    EXPECT_NE(r.confidence.reason.find("turned 180 deg"), std::string::npos) << r.confidence.reason;
  }
  // Started 10 m from the vehicle, the region holds ground only: no match.
  const Rigid3 truth = standing(m, 30, -3, -0.7);
  const LidarFitResult away = fit_model_to_lidar(m, standing(m, 30, 7, -0.7), cast_sweep(m, truth, 0.02, 1), {0, 1.7, 0});
  EXPECT_EQ(away.confidence.verdict, MatchVerdict::no_match) << away.confidence.reason;
}

// The cameras' silhouette term: an image of the model's projection (white on black,
// every triangle filled by hand) scores low at the truth and high half a metre off, and
// with it the fit still lands on the truth.
// Free space (LidarFitModel::see_through): the sweep of an APC and its ground. At the
// truth every return whose ray meets the model lies on it; a tank (larger) laid over the
// APC's returns hides ground the lidar saw, and that ground, given to the fit as
// free-space returns, raises the tank's error by exactly the hidden returns' count over
// the region's.
TEST(LidarFit, FreeSpaceReturnsTellAModelTheSensorSeesThrough) {
  const Model apc = builtin_model("apc"), tank = builtin_model("tank");
  const Rigid3 truth = standing(apc, 15, 3, 0.4);
  const std::vector<Eigen::Vector3f> sweep = cast_sweep(apc, truth, 0, 3);
  std::vector<Eigen::Vector3d> all, ground, region;
  for (const Eigen::Vector3f& p : sweep) {
    all.push_back(p.cast<double>());
    if (std::hypot(p.x() - 15, p.z() - 3) > 8) continue;
    (p.y() < 0.25 ? ground : region).push_back(p.cast<double>());
  }
  ASSERT_GT(ground.size(), 100u);
  ASSERT_GT(region.size(), 200u);
  const Eigen::Vector3d lidar(0, 1.7, 0);
  const LidarFitModel on_apc(apc), on_tank(tank);
  const LidarFitModel::SeeThrough at_truth = on_apc.see_through(truth, all, lidar, 0.3);
  EXPECT_GT(at_truth.on_surface, 200);
  EXPECT_EQ(at_truth.beyond, 0);
  const Rigid3 tank_there = standing(tank, 15, 3, 0.4);
  const LidarFitModel::SeeThrough hidden = on_tank.see_through(tank_there, ground, lidar, 0.3);
  EXPECT_GT(hidden.beyond, 20);
  EXPECT_GT(on_tank.see_through(tank_there, all, lidar, 0.3).fraction(), 0.05);
  // As free-space returns in a fit's error: + beyond / region points, nothing for the APC.
  LidarFitOptions o;
  o.free_space_margin_m = 0.3;
  o.max_evaluations = 1;  // the error at the start only
  o.rival_headings.clear();
  const double plain = on_tank.error(tank_there, region, lidar, o);
  const LidarFitResult with_ground = fit_model_to_points(on_tank, tank_there, region, lidar, o, {}, ground);
  EXPECT_NEAR(with_ground.start_error, plain + double(hidden.beyond) / region.size(), 1e-9);
  EXPECT_NEAR(fit_model_to_points(on_apc, truth, region, lidar, o, {}, ground).start_error, on_apc.error(truth, region, lidar, o), 1e-9);
}

TEST(LidarFit, CameraSilhouetteTermScoresTheProjection) {
  const Model apc = builtin_model("apc");
  const Rigid3 truth = standing(apc, 20, 2, 0.4);
  Pinhole k;
  k.su = k.sv = 800, k.tu = 319.5, k.tv = 239.5, k.width = 640, k.height = 480;
  // A camera at the lidar, looking along world +x (camera +z), +x right = world +z, +y down.
  Eigen::Matrix3d r;
  r << 0, 0, 1, 0, -1, 0, 1, 0, 0;
  const Rigid3 camera_from_world = Rigid3(Eigen::Quaterniond(r), Eigen::Vector3d::Zero()) *
                                   Rigid3(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0, -1.7, 0));
  cv::Mat image(480, 640, CV_8UC3, cv::Scalar(0, 0, 0));
  for (const Face& f : apc.faces)
    for (const auto& t : f.triangles) {
      std::vector<cv::Point> poly;
      for (int i = 0; i < 3; ++i) {
        const Eigen::Vector3d c = camera_from_world * (truth * apc.vertices[t[i]]);
        poly.emplace_back(static_cast<int>(std::lround(k.su * c.x() / c.z() + k.tu)), static_cast<int>(std::lround(k.sv * c.y() / c.z() + k.tv)));
      }
      cv::fillConvexPoly(image, poly, cv::Scalar(255, 255, 255));
    }
  OpticalTermOptions optical;
  optical.gradient_upsample = 1;
  const FitCamera camera{k, camera_from_world, make_gradient_image(image, optical)};
  const FeaturePredictor predictor(apc);
  const double at_truth = camera_silhouette_term(predictor, camera, truth);
  const double off = camera_silhouette_term(predictor, camera, Rigid3(truth.rotation, truth.translation + Eigen::Vector3d(0, 0, 0.5)));
  EXPECT_LT(at_truth, 0.35);
  EXPECT_GT(off, at_truth + 0.3);
  LidarFitOptions o;
  o.camera_weight = 0.5;
  const std::vector<Eigen::Vector3f> sweep = cast_sweep(apc, truth, 0.02, 3);
  const Rigid3 start = standing(apc, 20.6, 1.3, 0.4 + 0.15);
  const LidarFitResult fit = fit_model_to_lidar(apc, start, sweep, {0, 1.7, 0}, o, {camera});
  const Eigen::Vector3d d = fit.world_from_model.translation - truth.translation;
  EXPECT_LT(std::hypot(d.x(), d.z()), 0.05) << d.transpose();
}

}  // namespace
}  // namespace mv
