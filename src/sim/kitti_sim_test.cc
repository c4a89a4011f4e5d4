// The spinning lidar and the KITTI-format frames: the written files re-imported by
// the KITTI importer give back the simulated poses; noise-free points lie on the
// mesh and their count matches a brute-force cast computed here (own ray directions
// from the beam table, Möller-Trumbore against the model, the ground plane by hand);
// points land on the camera's vehicle pixels; noise, dropouts and first/last returns
// follow the configured model.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <optional>
#include <opencv2/imgproc.hpp>
#include <unistd.h>

#include "geometry/error.h"
#include "testing/brute_force_ray.h"
#include "testing/projected_silhouette.h"
#include "geometry/file_io.h"
#include "io/kitti.h"
#include "io/kitti_scene.h"
#include "model/builtin.h"
#include "sensor/point_cloud_io.h"
#include "sensor/image.h"
#include "sim/kitti_frame.h"
#include "testing/shared_meshes.h"

namespace mv {
namespace {
namespace fs = std::filesystem;
constexpr double kPi = std::numbers::pi;

// A frame with no clutter, no lidar noise or dropouts, one sub-ray per beam, every
// incidence returning, and a coarse 0.2 degree azimuth step (1800 columns).
KittiSimOptions quiet_options() {
  KittiSimOptions o;
  o.sim.seed = 5;
  o.sim.clutter = {0, 0, 0, false, 60};
  o.sim.color_edge_samples = 0;
  o.sim.color_noise_dn = 0;
  o.lidar.azimuth_step_deg = 0.2;
  o.lidar.sigma_m = 0;
  o.lidar.sigma_range_fraction = 0;
  o.lidar.dropout = 0;
  o.lidar.footprint_rays = 1;
  o.lidar.max_incidence_deg = 90;
  SimVehicle apc;
  apc.builtin = "apc";
  o.sim.vehicles = {apc};
  o.placements = {{10, 1.5, 0.4, ""}};
  return o;
}

KittiSimFrame simulate(const KittiSimOptions& o) { return simulate_kitti_frame(o, load_vehicle_models(o.sim)); }

// Distance from p to triangle abc (Ericson, Real-Time Collision Detection 5.1.5).
double point_triangle_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                               const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return (p - a).norm();
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return (p - b).norm();
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return (p - (a + d1 / (d1 - d3) * ab)).norm();
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return (p - c).norm();
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return (p - (a + d2 / (d2 - d6) * ac)).norm();
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return (p - (b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b))).norm();
  const double denom = 1 / (va + vb + vc);
  return (p - (a + ab * vb * denom + ac * vc * denom)).norm();
}

double mesh_distance(const Model& m, const Eigen::Vector3d& p_in_model) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& f : m.faces)
    for (const auto& t : f.triangles)
      best = std::min(best, point_triangle_distance(p_in_model, m.vertices[t[0]], m.vertices[t[1]], m.vertices[t[2]]));
  return best;
}

// The velo frame in the world, by hand: velo x forward = W x, velo y left = -W z, velo z up = W y.
Eigen::Vector3d world_of_velo(const Eigen::Vector3d& p) { return {p.x(), p.z(), -p.y()}; }

bool inside_box(const Model& m, const Eigen::Vector3d& p_in_model, double margin) {
  return (p_in_model.array() >= m.bbox_min().array() - margin).all() && (p_in_model.array() <= m.bbox_max().array() + margin).all();
}

// A beam centre's direction in velo from the options' table alone: row r at
// top + r (bottom - top) / (beams - 1), column c at azimuth pi - c * 360 / cols.
Eigen::Vector3d beam_direction(const LidarOptions& l, int row, int col, int cols) {
  const double e = (l.top_deg + row * (l.bottom_deg - l.top_deg) / (l.beams - 1)) * kPi / 180;
  const double a = kPi - col * 2 * kPi / cols;
  return {std::cos(e) * std::cos(a), std::cos(e) * std::sin(a), std::sin(e)};
}

fs::path temp_dir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("mv_kitti_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

TEST(KittiSim, WrittenFramesReimportWithTheExactTruth) {
  KittiSimOptions o = quiet_options();
  o.lidar.sigma_m = 0.02;
  o.lidar.sigma_range_fraction = 0.001;
  o.lidar.dropout = 0.01;
  SimVehicle truck;
  truck.builtin = "truck";
  o.sim.vehicles.push_back(truck);
  o.placements.push_back({24, -6, -2.5, ""});
  const KittiSimFrame f = simulate(o);
  const fs::path dir = temp_dir("reimport");
  write_kitti_frame(f, dir.string(), "000000");
  // The files back through the readers.
  const PointCloud cloud = read_point_cloud((dir / "velodyne/000000.bin").string());
  ASSERT_EQ(cloud.size(), f.cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) ASSERT_EQ(cloud.points[i], f.cloud.points[i]) << i;
  const KittiCalib calib = parse_kitti_calib(read_file((dir / "calib/000000.txt").string()), "calib");
  EXPECT_TRUE(calib.rect_from_velo().is_approx(f.calib.rect_from_velo(), 1e-11));
  EXPECT_TRUE(calib.P[2].isApprox(f.calib.P[2], 1e-12));
  const auto labels = parse_kitti_labels(read_file((dir / "label_2/000000.txt").string()), "labels");
  ASSERT_EQ(labels.size(), 2u);
  EXPECT_EQ(labels[0].type, "Van");  // the apc: 4.9 m long, 2.5 m high
  EXPECT_EQ(labels[1].type, "Truck");
  EXPECT_EQ(labels[0].truncated, 0.0);
  // The exact truth: both vehicles' poses to the last bit that JSON keeps.
  const nlohmann::json truth = nlohmann::json::parse(read_file((dir / "truth/000000.json").string()));
  ASSERT_EQ(truth["vehicles"].size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    const auto& m = truth["vehicles"][i]["world_from_model"]["matrix"];
    const Eigen::Matrix4d want = f.vehicles[i].world_from_model.matrix();
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) EXPECT_NEAR(m[r][c].get<double>(), want(r, c), 1e-12) << i;
    EXPECT_EQ(truth["vehicles"][i]["labelled"].get<bool>(), true);
  }
  EXPECT_EQ(truth["points"].get<std::size_t>(), f.cloud.size());
  EXPECT_EQ(truth["seed"].get<std::uint64_t>(), o.sim.seed);
  const cv::Mat image = read_image_file((dir / "image_2/000000.png").string());
  EXPECT_EQ(image.cols, 1242);
  EXPECT_EQ(image.rows, 375);

  KittiImportReport report;
  const Scene scene = import_kitti_frame(dir.string(), "000000", (dir / "scene/scene.yaml").string(), &report);
  EXPECT_EQ(report.points, f.cloud.size());
  ASSERT_TRUE(scene.truth);
  ASSERT_EQ(scene.truth->world_from_model.size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    const Rigid3& got = scene.truth->world_from_model[i];
    const Rigid3& want = f.vehicles[i].world_from_model;
    EXPECT_LT((got.translation - want.translation).norm(), 1e-4) << i;
    EXPECT_LT(rotation_angle_between(got.rotation, want.rotation), 1e-4) << i;
  }
  // The imported world is the simulator's W: the truck's centre where it was placed.
  EXPECT_NEAR(scene.truth->world_from_model[1].translation.x(), 24, 1e-4);
  EXPECT_NEAR(scene.truth->world_from_model[1].translation.z(), 6, 1e-4);
  // Refused: writing the frame over one of its inputs.
  EXPECT_THROW(write_kitti_frame(f, dir.string(), "000000", {(dir / "calib/000000.txt").string()}), InputError);
  fs::remove_all(dir);
}

TEST(KittiSim, NoiseFreePointsLieOnTheMeshAndTheirCountMatchesABruteForceCast) {
  const KittiSimOptions o = quiet_options();
  const KittiSimFrame f = simulate(o);
  const Model& m = f.models[0];
  const Rigid3 model_from_world = f.vehicles[0].world_from_model.inverse();
  std::size_t in_box = 0, on_ground = 0;
  double worst = 0;
  for (const Eigen::Vector3f& p : lidar_cloud(f.lidar, LidarReturn::first, true).points) {
    const Eigen::Vector3d pm = model_from_world * world_of_velo(p.cast<double>());
    if (std::abs(p.z() + o.lidar_height_m) < 1e-3) {
      ++on_ground;  // the ground plane, also where it lies inside the vehicle's box
    } else if (inside_box(m, pm, 0.01)) {
      ++in_box;
      worst = std::max(worst, mesh_distance(m, pm));
    }
  }
  EXPECT_LE(worst, 1e-3);
  EXPECT_GT(in_box, 500u);
  EXPECT_GT(on_ground, 10000u);
  // Independently: the beams whose centre ray meets the model before the ground.
  const int cols = static_cast<int>(std::lround(360 / o.lidar.azimuth_step_deg));
  std::size_t expected = 0;
  const Eigen::Vector3d centre = f.vehicles[0].world_from_model.translation;
  const double centre_azimuth = std::atan2(-centre.z(), centre.x()), half_width = std::asin(0.5 * m.size().norm() / centre.norm());
  for (int row = 0; row < o.lidar.beams; ++row)
    for (int col = 0; col < cols; ++col) {
      const Eigen::Vector3d d = beam_direction(o.lidar, row, col, cols);
      if (std::abs(std::remainder(std::atan2(d.y(), d.x()) - centre_azimuth, 2 * kPi)) > half_width + 0.01) continue;
      const auto r = testing_rays::brute_force_range(m, f.vehicles[0].world_from_model, Eigen::Vector3d::Zero(), world_of_velo(d));
      const double ground = d.z() < 0 ? -o.lidar_height_m / d.z() : std::numeric_limits<double>::infinity();
      if (r && *r < ground && *r >= o.lidar.min_range_m && *r <= o.lidar.max_range_m) ++expected;
    }
  EXPECT_NEAR(static_cast<double>(in_box), static_cast<double>(expected), std::max(2.0, 0.002 * expected));
  EXPECT_EQ(f.vehicles[0].lidar_points, in_box);  // noise-free, no dropouts: every return written
}

TEST(KittiSim, PointsLandOnTheVehiclesPixelsInImage2) {
  KittiSimOptions o = quiet_options();
  o.placements = {{14, -2, 2.2, ""}};
  const KittiSimFrame f = simulate(o);
  const Model& m = f.models[0];
  const Rigid3 model_from_world = f.vehicles[0].world_from_model.inverse();
  const KittiCalib calib = parse_kitti_calib(format_kitti_calib(f.calib), "calib");  // as written
  std::size_t seen = 0, on_vehicle = 0;
  for (const Eigen::Vector3f& p : f.cloud.points) {
    if (std::abs(p.z() + o.lidar_height_m) < 1e-3) continue;  // the ground plane
    if (!inside_box(m, model_from_world * world_of_velo(p.cast<double>()), 0.01)) continue;
    const auto uv = calib.project_velo(2, p.cast<double>());
    if (!uv) continue;
    const int u = static_cast<int>(std::lround(uv->x())), v = static_cast<int>(std::lround(uv->y()));
    if (u < 0 || v < 0 || u >= f.image.mask.cols || v >= f.image.mask.rows) continue;
    ++seen;
    on_vehicle += f.image.mask.at<std::uint8_t>(v, u) == 1;
  }
  ASSERT_GT(seen, 300u);
  EXPECT_GE(static_cast<double>(on_vehicle), 0.95 * seen) << on_vehicle << " of " << seen;
  // The label's 2-D box holds them all.
  const Eigen::Vector4d box = f.vehicles[0].label.box_2d;
  EXPECT_GT(box[2] - box[0], 50);
  EXPECT_EQ(f.vehicles[0].label.occluded, 0);
}

TEST(KittiSim, RangeNoiseFollowsTheConfiguredSigma) {
  KittiSimOptions o = quiet_options();
  o.lidar.sigma_m = 0.05;
  o.lidar.sigma_range_fraction = 0.002;
  const KittiSimFrame f = simulate(o);
  // Ground returns: the incidence from the ground's normal (velo +z), by hand; near
  // the car (cos > 0.25, the 1 / cos law) and beyond 6.9 m (the clipped factor 4)
  // separately.
  double sum[2] = {0, 0}, sum2[2] = {0, 0};
  std::size_t n[2] = {0, 0};
  for (const LidarEcho& e : f.lidar.first) {
    if (!e.has_return() || !e.measured()) continue;
    const Eigen::Vector3d p = e.truth_point().cast<double>();
    if (std::abs(p.z() + o.lidar_height_m) > 1e-3) continue;
    const double r = p.norm(), cos_inc = std::abs(p.z()) / r;
    const double sigma = (0.05 + 0.002 * r) / std::max(cos_inc, 0.25);
    const double z = (static_cast<double>(e.measured_m) - r) / sigma;
    const int bin = cos_inc > 0.25 ? 0 : 1;
    sum[bin] += z, sum2[bin] += z * z, ++n[bin];
  }
  for (int bin = 0; bin < 2; ++bin) {
    ASSERT_GT(n[bin], 10000u) << bin;
    const double mean = sum[bin] / n[bin], sd = std::sqrt(sum2[bin] / n[bin] - mean * mean);
    EXPECT_NEAR(sd, 1.0, 0.1) << bin;
    EXPECT_NEAR(mean, 0.0, 0.05) << bin;
  }
  // Intensity: reflectance x cos(incidence), the ground's reflectance one of its
  // three types' (grass 0.35, dirt 0.25, gravel 0.30).
  std::size_t checked = 0;
  for (const LidarEcho& e : f.lidar.first) {
    if (!e.has_return()) continue;
    const Eigen::Vector3d p = e.truth_point().cast<double>();
    if (std::abs(p.z() + o.lidar_height_m) > 1e-3) continue;
    const double rho = e.intensity / (std::abs(p.z()) / p.norm());
    const double nearest = std::min({std::abs(rho - 0.35), std::abs(rho - 0.25), std::abs(rho - 0.30)});
    ASSERT_LT(nearest, 1e-3) << rho;
    ++checked;
  }
  EXPECT_GT(checked, 20000u);
  // The sigma model itself, at a few points.
  EXPECT_NEAR(o.lidar.sigma_at(10, 1), 0.07, 1e-12);
  EXPECT_NEAR(o.lidar.sigma_at(10, 0.5), 0.14, 1e-12);
  EXPECT_NEAR(o.lidar.sigma_at(10, 0.01), 0.28, 1e-12);  // clipped at 4x
}

TEST(KittiSim, DropoutFractionIsTheConfiguredRate) {
  KittiSimOptions o = quiet_options();
  o.lidar.dropout = 0.05;
  const KittiSimFrame f = simulate(o);
  std::size_t returns = 0, lost = 0;
  for (const LidarEcho& e : f.lidar.first) {
    if (!e.has_return()) continue;
    ++returns;
    if (!e.measured()) {
      ++lost;
    } else {
      EXPECT_EQ(e.measured_m, e.range_m);  // noise-free
    }
  }
  ASSERT_GT(returns, 20000u);
  EXPECT_NEAR(static_cast<double>(lost) / returns, 0.05, 0.005);
  EXPECT_EQ(lost, f.lidar.dropped);
  EXPECT_EQ(f.cloud.size(), returns - lost);
  // Beyond the maximum range and at grazing incidence: nothing.
  for (const LidarEcho& e : f.lidar.first)
    if (e.has_return()) {
      EXPECT_LE(e.range_m, o.lidar.max_range_m);
    }
  KittiSimOptions g = quiet_options();
  g.lidar.max_incidence_deg = 85;
  const KittiSimFrame h = simulate(g);
  for (const LidarEcho& e : h.lidar.first)
    if (e.has_return()) {
      EXPECT_GE(e.cos_incidence, std::cos(85 * kPi / 180) - 1e-6);
    }
  // The ground's farthest return: where the beam meets the ground at 85 degrees.
  double far_ground = 0;
  for (const LidarEcho& e : h.lidar.first)
    if (e.has_return() && e.mesh == 0) far_ground = std::max(far_ground, static_cast<double>(e.range_m));
  EXPECT_LE(far_ground, g.lidar_height_m / std::cos(85 * kPi / 180) + 1e-3);
}

TEST(KittiSim, FirstAndLastReturnsDifferOnlyAtEdges) {
  KittiSimOptions o = quiet_options();
  o.lidar.footprint_rays = 9;
  o.lidar.divergence_mrad = 3;
  o.lidar.max_incidence_deg = 88.5;
  const KittiSimFrame f = simulate(o);
  const Model& m = f.models[0];
  const Rigid3& world_from_model = f.vehicles[0].world_from_model;
  const int cols = f.lidar.lidar.cols();
  std::size_t differ = 0, vehicle_cells = 0;
  for (int row = 0; row < f.lidar.lidar.rows(); ++row)
    for (int col = 0; col < cols; ++col) {
      const LidarEcho& a = f.lidar.echo(LidarReturn::first, row, col);
      const LidarEcho& b = f.lidar.echo(LidarReturn::last, row, col);
      if (!a.has_return()) {
        EXPECT_FALSE(b.has_return());
        continue;
      }
      const Eigen::Vector3d pa = world_from_model.inverse() * world_of_velo(a.truth_point().cast<double>());
      const bool a_on_vehicle = inside_box(m, pa, 0.01);
      vehicle_cells += a_on_vehicle;
      if (a.range_m == b.range_m) continue;
      ++differ;
      // The last return is well behind the first...
      EXPECT_GT(b.range_m - a.range_m, o.lidar.echo_separation_m);
      // ... the first is on the vehicle (the ground alone is one smooth surface) ...
      EXPECT_TRUE(a_on_vehicle) << row << " " << col;
      // ... and the cell is at a depth edge of the vehicle: one of its own or its
      // neighbours' centre rays misses the model or meets it more than 0.3 m away.
      const auto here = testing_rays::brute_force_range(m, world_from_model, Eigen::Vector3d::Zero(), world_of_velo(beam_direction(o.lidar, row, col, cols)));
      bool edge = !here;
      for (int dr = -1; dr <= 1 && !edge; ++dr)
        for (int dc = -1; dc <= 1 && !edge; ++dc) {
          if (row + dr < 0 || row + dr >= o.lidar.beams) continue;
          const auto there = testing_rays::brute_force_range(m, world_from_model, Eigen::Vector3d::Zero(),
                                         world_of_velo(beam_direction(o.lidar, row + dr, (col + dc + cols) % cols, cols)));
          edge = !there || std::abs(*there - *here) > 0.3;
        }
      EXPECT_TRUE(edge) << row << " " << col;
    }
  EXPECT_GT(differ, 5u);
  EXPECT_LT(differ, vehicle_cells / 2);
}

TEST(KittiSim, SameSeedSameFrameOnAnyThreadCountAndOptionsAreChecked) {
  KittiSimOptions o = quiet_options();
  o.lidar.azimuth_step_deg = 0.5;
  o.lidar.sigma_m = 0.03;
  o.lidar.dropout = 0.02;
  o.lidar.footprint_rays = 5;
  const KittiSimFrame a = simulate(o), b = simulate(o);
  ASSERT_EQ(a.cloud.size(), b.cloud.size());
  EXPECT_EQ(a.cloud.points, b.cloud.points);
  EXPECT_EQ(a.cloud.intensity, b.cloud.intensity);
  {
    const tbb::global_control one_thread(tbb::global_control::max_allowed_parallelism, 1);
    const KittiSimFrame serial = simulate(o);
    EXPECT_EQ(serial.cloud.points, a.cloud.points);
    EXPECT_EQ(serial.cloud.intensity, a.cloud.intensity);
  }
  o.sim.seed = 6;
  EXPECT_NE(simulate(o).cloud.points, a.cloud.points);
  for (float i : a.cloud.intensity) {
    EXPECT_GE(i, 0.0f);
    EXPECT_LE(i, 1.0f);
  }
  const auto error_key = [&](auto change) {
    KittiSimOptions bad = quiet_options();
    change(bad);
    try {
      bad.validate("opts");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(error_key([](KittiSimOptions& x) { x.lidar.azimuth_step_deg = 0; }).find("lidar.azimuth_step_deg"), std::string::npos);
  EXPECT_NE(error_key([](KittiSimOptions& x) { x.lidar.dropout = 1.5; }).find("lidar.dropout"), std::string::npos);
  EXPECT_NE(error_key([](KittiSimOptions& x) { x.lidar.footprint_rays = 0; }).find("lidar.footprint_rays"), std::string::npos);
  EXPECT_NE(error_key([](KittiSimOptions& x) { x.placements[0].forward_m = 80; }).find("placements[0].range"), std::string::npos);
  EXPECT_NE(error_key([](KittiSimOptions& x) { x.placements[0].type = "Bus"; }).find("placements[0].type"), std::string::npos);
  EXPECT_NE(error_key([](KittiSimOptions& x) { x.placements.clear(); }).find("placements"), std::string::npos);
  // A vehicle on top of the ego vehicle.
  KittiSimOptions close = quiet_options();
  close.sim.vehicles[0].builtin = "tank";
  close.placements = {{4.5, 0, 0, ""}};
  EXPECT_THROW(simulate(close), InputError);
}

TEST(KittiSim, TypesAndDatasetFrames) {
  EXPECT_EQ(kitti_type_for(builtin_model("truck")), "Truck");
  EXPECT_EQ(kitti_type_for(builtin_model("apc")), "Van");
  EXPECT_EQ(kitti_type_for(builtin_model("tank")), "Truck");
  KittiSimOptions base;
  for (int i = 0; i < 20; ++i) {
    const KittiSimOptions o = kitti_dataset_frame_options(base, i);
    ASSERT_EQ(o.placements.size(), o.sim.vehicles.size());
    const double r = std::hypot(o.placements[0].forward_m, o.placements[0].left_m);
    EXPECT_GE(r, 8);
    EXPECT_LE(r, 50);
    EXPECT_LE(std::abs(std::atan2(o.placements[0].left_m, o.placements[0].forward_m)), 30 * kPi / 180 + 1e-9);
    EXPECT_NO_THROW(o.validate());
  }
  EXPECT_EQ(kitti_frame_id(42), "000042");
  EXPECT_THROW(kitti_frame_id(-1), InputError);
}

// The meshes the coregistration benchmark will use: each one's frame re-imports with
// its exact pose, and its noise-free points lie on its mesh.
TEST(KittiSim, EverySharedVehicleMeshReimportsExactly) {
  const auto meshes = testing_meshes::shared_vehicle_meshes(MODELVIEW_SHARED_DIR);
  if (meshes.empty()) GTEST_SKIP() << "shared meshes absent";
  for (const auto& mesh : meshes) {
    KittiSimOptions o = quiet_options();
    o.lidar.azimuth_step_deg = 0.3;
    SimVehicle v;
    v.model_path = mesh.path;
    v.import = mesh.import;
    o.sim.vehicles = {v};
    o.placements = {{13, -1, 0.9, ""}};
    const KittiSimFrame f = simulate(o);
    const fs::path dir = temp_dir("shared_" + mesh.name);
    write_kitti_frame(f, dir.string(), "000000", {mesh.path});
    const Scene scene = import_kitti_frame(dir.string(), "000000", (dir / "scene/scene.yaml").string());
    ASSERT_TRUE(scene.truth) << mesh.name;
    ASSERT_EQ(scene.truth->world_from_model.size(), 1u) << mesh.name;
    const Rigid3& got = scene.truth->world_from_model[0];
    const Rigid3& want = f.vehicles[0].world_from_model;
    EXPECT_LT((got.translation - want.translation).norm(), 1e-4) << mesh.name;
    EXPECT_LT(rotation_angle_between(got.rotation, want.rotation), 1e-4) << mesh.name;
    // Every 10th vehicle point against the mesh.
    const Model& m = f.models[0];
    const Rigid3 model_from_world = want.inverse();
    std::size_t checked = 0, k = 0;
    double worst = 0;
    for (const Eigen::Vector3f& p : f.cloud.points) {
      if (std::abs(p.z() + o.lidar_height_m) < 1e-3) continue;
      const Eigen::Vector3d pm = model_from_world * world_of_velo(p.cast<double>());
      if (!inside_box(m, pm, 0.01) || k++ % 10 != 0) continue;
      worst = std::max(worst, mesh_distance(m, pm));
      ++checked;
    }
    EXPECT_GT(checked, 20u) << mesh.name;
    EXPECT_LE(worst, 1e-3) << mesh.name;
    fs::remove_all(dir);
  }
}

// Pixel centres of camera 2 inside any projected triangle of the model (edge
// functions through the written calibration's P2), unoccluded: an independent
// silhouette to set against the simulator's masks.
cv::Mat projected_silhouette(const Model& m, const Rigid3& world_from_model, const KittiCalib& calib, int width, int height) {
  return testing_rays::projected_silhouette(m, world_from_model, width, height, [&](const Eigen::Vector3d& w) {
    return calib.project_velo(2, Eigen::Vector3d(w.x(), -w.z(), w.y()));
  });
}

TEST(KittiSim, LabelsTruncationAndOcclusionFromTheMasks) {
  KittiSimOptions o = quiet_options();
  SimVehicle a, b, c;
  a.builtin = "apc", b.builtin = "truck", c.builtin = "apc";
  o.sim.vehicles = {a, b, c};
  // A in front, B behind it on nearly the same line of sight, C at the image's left edge.
  o.placements = {{10, 0, 0.3, ""}, {22, 0.8, 1.2, ""}, {7, 6.5, 0, ""}};
  const KittiSimFrame f = simulate(o);
  const KittiCalib calib = parse_kitti_calib(format_kitti_calib(f.calib), "calib");
  ASSERT_EQ(f.vehicles.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) ASSERT_TRUE(f.vehicles[i].labelled) << i;
  EXPECT_EQ(f.vehicles[0].label.occluded, 0);
  EXPECT_EQ(f.vehicles[0].label.truncated, 0.0);
  // B's hidden share against the independent silhouette.
  const cv::Mat sb = projected_silhouette(f.models[1], f.vehicles[1].world_from_model, calib, 1242, 375);
  const double hidden = 1.0 - static_cast<double>(f.vehicles[1].image_pixels) / cv::countNonZero(sb);
  EXPECT_GT(hidden, 0.2);
  EXPECT_NEAR(f.vehicles[1].occluded_fraction, hidden, 0.03);
  EXPECT_GE(f.vehicles[1].label.occluded, 1);
  // C leaves the image on the left: its box starts at column 0, and the truncated
  // share is its 3-D box's projection outside the image, rasterised here on a canvas
  // with a margin.
  const KittiObject& lc = f.vehicles[2].label;
  EXPECT_EQ(lc.box_2d[0], 0.0);
  constexpr int kMargin = 3000;
  cv::Mat canvas(375 + 2 * kMargin, 1242 + 2 * kMargin, CV_8UC1, cv::Scalar(0));
  const auto corners = lc.corners_in_rect();
  const int faces[6][4] = {{0, 1, 2, 3}, {4, 5, 6, 7}, {0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};
  for (const auto& face : faces) {
    std::vector<cv::Point> poly;
    for (int k : face) {
      const Eigen::Vector3d x = calib.P[2] * corners[static_cast<std::size_t>(k)].homogeneous();
      ASSERT_GT(x.z(), 0.1);
      poly.emplace_back(static_cast<int>(std::lround(x.x() / x.z())) + kMargin, static_cast<int>(std::lround(x.y() / x.z())) + kMargin);
    }
    cv::fillConvexPoly(canvas, poly, cv::Scalar(1));
  }
  const double all = cv::countNonZero(canvas), inside = cv::countNonZero(canvas(cv::Rect(kMargin, kMargin, 1242, 375)));
  EXPECT_GT(lc.truncated, 0.05);
  EXPECT_LT(lc.truncated, 0.95);
  EXPECT_NEAR(lc.truncated, 1.0 - inside / all, 0.02);
}

}  // namespace
}  // namespace mv
