// MS2's calibration dump and a frame as a scene: the parser against hand-written
// dumps, the chained extrinsics against the file's numbers composed by hand, and on
// the shared frames the eq 19 mapping the scene gives aligning thermal edges with
// colour edges (and doing so better than the alternatives a misread calibration gives).
#include "io/ms2_scene.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <filesystem>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "fusion/pixel_mapping.h"
#include "geometry/error.h"
#include "sensor/image.h"

namespace mv {
namespace {
namespace fs = std::filesystem;

TEST(Ms2Calib, ReadsNumPysPrintOfMatricesAndVectors) {
  const auto c = parse_ms2_calib(
      "K_thrL:\n [[387.78695052   0.         300.82013702]\n [  0.         387.78695052 151.62576294]\n [  0.   0.   1.        ]]\n"
      "T_thrR:\n [[-303.89951424]\n [   0.        ]\n [   0.        ]]\nv:\n [1 2.5e-3 -4]\n",
      "calib.txt");
  ASSERT_EQ(c.size(), 3u);
  const Eigen::MatrixXd& k = c.at("K_thrL");
  ASSERT_EQ(k.rows(), 3);
  ASSERT_EQ(k.cols(), 3);
  EXPECT_DOUBLE_EQ(k(0, 0), 387.78695052);
  EXPECT_DOUBLE_EQ(k(1, 2), 151.62576294);
  EXPECT_DOUBLE_EQ(k(2, 2), 1.0);
  ASSERT_EQ(c.at("T_thrR").rows(), 3);
  EXPECT_DOUBLE_EQ(c.at("T_thrR")(0, 0), -303.89951424);
  ASSERT_EQ(c.at("v").cols(), 3);
  EXPECT_DOUBLE_EQ(c.at("v")(0, 1), 2.5e-3);
}

TEST(Ms2Calib, RefusesWhatIsNotADump) {
  const auto refused = [](const std::string& text, const std::string& says) {
    try {
      parse_ms2_calib(text, "calib.txt");
      ADD_FAILURE() << "accepted: " << text;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("calib.txt"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(says), std::string::npos) << e.what();
    }
  };
  refused("[[1 2]]\n", "name");
  refused("A:\nB:\n [[1]]\n", "<A>");
  refused("A:\n [[1 2]\n [3]]\n", "rows of different lengths");
  refused("A:\n [[1 x]]\n", "'x' is not a number");
  refused("A:\n [[1 nan]]\n", "finite");
  refused("A:\n [[1]]\nA:\n [[2]]\n", "given twice");
  refused("A:\n [[[1]]]\n", "nested");
  refused("A:\n [[1 2]\n", "not closed");
  refused("A:\n [[1]] 7\n", "after the matrix");
  refused("A:\n", "has no matrix");
}

const fs::path kMs2 = fs::path(MODELVIEW_SHARED_DIR) / "data/ms2-rgb-thermal";

fs::path temp_dir() {
  const fs::path out = fs::temp_directory_path() / ("mv_ms2_" + std::to_string(::getpid()));
  fs::create_directories(out);
  return out;
}

TEST(Ms2Scene, ExtrinsicsChainAsTheDumpSays) {
  // A dump written here: the colour camera 10 cm right of the NIR one, the thermal
  // 30 cm below it and turned 10 degrees about x, the right thermal 0.3 m to the left.
  const fs::path out = temp_dir();
  for (const char* side : {"left", "right"}) {
    fs::create_directories(out / side);
    cv::Mat rgb(40, 60, CV_8UC3, cv::Scalar(10, 20, 30)), thr(20, 30, CV_16UC1, cv::Scalar(4000));
    write_image_file((out / side / "000001_rgb.png").string(), rgb);
    write_image_file((out / side / "000001_thr.png").string(), thr);
  }
  const double a = 10 * M_PI / 180;
  std::ostringstream text;
  text.precision(17);
  text << "K_rgbL:\n [[50 0 30]\n [0 50 20]\n [0 0 1]]\nK_rgbR:\n [[50 0 30]\n [0 50 20]\n [0 0 1]]\n"
       << "K_thrL:\n [[25 0 15]\n [0 25 10]\n [0 0 1]]\nK_thrR:\n [[25 0 15]\n [0 25 10]\n [0 0 1]]\n"
       << "R_nir2rgb:\n [[1 0 0]\n [0 1 0]\n [0 0 1]]\nT_nir2rgb:\n [[-100]\n [0]\n [0]]\n"
       << "R_nir2thr:\n [[1 0 0]\n [0 " << std::cos(a) << " " << -std::sin(a) << "]\n [0 " << std::sin(a) << " "
       << std::cos(a) << "]]\nT_nir2thr:\n [[0]\n [300]\n [0]]\n"
       << "T_thrR:\n [[-300]\n [0]\n [0]]\nR_thrR:\n [[1 0 0]\n [0 1 0]\n [0 0 1]]\n";
  std::ofstream(out / "calib.txt") << text.str();
  for (const char* side : {"left", "right"}) {
    SCOPED_TRACE(side);
    Ms2Frame f{out.string(), "000001", side, (out / "calib.txt").string()};
    const Scene s = import_ms2_frame(f, (out / (std::string(side) + ".yaml")).string());
    const Rig rig = load_scene((out / (std::string(side) + ".yaml")).string()).rig();
    ASSERT_EQ(rig.sensor(0).kind, SensorKind::color);
    ASSERT_EQ(rig.sensor(1).kind, SensorKind::thermal);
    EXPECT_EQ(rig.sensor(1).pinhole().width, 30);
    // A point 10 m ahead of the NIR camera, 1 m right: by hand in each camera.
    const Eigen::Vector3d x_nir(1, 0, 10);
    const Eigen::Vector3d in_color = x_nir + Eigen::Vector3d(-0.1, 0, 0);
    Eigen::Vector3d in_thermal(1, std::cos(a) * 0 - std::sin(a) * 10 + 0.3, std::sin(a) * 0 + std::cos(a) * 10);
    if (std::string(side) == "right") in_thermal.x() -= 0.3;
    const Rigid3 color_from_world = rig.sensor_from_world(0), thermal_from_world = rig.sensor_from_world(1);
    const Rigid3 thermal_from_color = thermal_from_world * color_from_world.inverse();
    EXPECT_LT((thermal_from_color * in_color - in_thermal).norm(), 1e-9);
    // The world's +y is up: the NIR camera's -y.
    const Eigen::Vector3d up_in_color = color_from_world.rotation * Eigen::Vector3d::UnitY();
    EXPECT_LT((up_in_color - Eigen::Vector3d(0, -1, 0)).norm(), 1e-9);
  }
  // An output that is an input is refused before anything is written.
  Ms2Frame f{out.string(), "000001", "left", (out / "calib.txt").string()};
  EXPECT_THROW(import_ms2_frame(f, (out / "calib.txt").string()), InputError);
  std::string bad = text.str();
  bad.replace(0, bad.find("K_rgbR"), "K_rgbL:\n [[50 0 30]\n [0 50 20]]\n");  // 2 x 3
  std::ofstream(out / "bad.txt") << bad;
  f.calib = (out / "bad.txt").string();
  try {
    import_ms2_frame(f, (out / "x.yaml").string());
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("K_rgbL: expected 3x3, got 2x3"), std::string::npos) << e.what();
  }
  fs::remove_all(out);
}

// Normalised cross-correlation of colour and thermal gradient magnitudes through a
// pixel map (colour pixel -> its thermal pixel).
double edge_agreement(const cv::Mat& rgb, const cv::Mat& thr, const PixelMap& map) {
  const auto gradient = [](const cv::Mat& img, int u, int v) {
    const auto at = [&](int x, int y) {
      return img.type() == CV_8UC3 ? (img.at<cv::Vec3b>(y, x)[0] + img.at<cv::Vec3b>(y, x)[1] + img.at<cv::Vec3b>(y, x)[2]) / 3.0
                                   : static_cast<double>(img.at<std::uint16_t>(y, x));
    };
    return std::hypot(at(u + 1, v) - at(u - 1, v), at(u, v + 1) - at(u, v - 1));
  };
  double sa = 0, sb = 0, saa = 0, sbb = 0, sab = 0, n = 0;
  for (int v = 1; v + 1 < rgb.rows; v += 2)
    for (int u = 1; u + 1 < rgb.cols; u += 2) {
      const std::int32_t t = map.at(u, v);
      if (t < 0) continue;
      const int ut = t % thr.cols, vt = t / thr.cols;
      if (ut < 1 || vt < 1 || ut + 1 >= thr.cols || vt + 1 >= thr.rows) continue;
      const double x = gradient(rgb, u, v), y = gradient(thr, ut, vt);
      sa += x, sb += y, saa += x * x, sbb += y * y, sab += x * y, n += 1;
    }
  return (sab / n - sa / n * sb / n) / std::sqrt((saa / n - sa * sa / n / n) * (sbb / n - sb * sb / n / n));
}

TEST(Ms2Scene, SharedFramesThermalEdgesLandOnColourEdges) {
  if (!fs::exists(kMs2)) GTEST_SKIP() << "shared data absent";
  const fs::path out = temp_dir();
  for (const char* frame : {"000011", "002079"}) {
    SCOPED_TRACE(frame);
    Ms2Frame f{kMs2.string(), frame, "left", (kMs2 / "calib_ms2_one_sequence.txt").string()};
    Ms2ImportReport r;
    import_ms2_frame(f, (out / "scene.yaml").string(), &r);
    EXPECT_EQ(r.color_width, 1224);
    EXPECT_EQ(r.thermal_width, 640);
    const Rig rig = load_scene((out / "scene.yaml").string()).rig();
    const Pinhole &ck = rig.sensor(0).pinhole(), &fk = rig.sensor(1).pinhole();
    const Rigid3 thermal_from_color = rig.sensor_from_world(1) * rig.sensor_from_world(0).inverse();
    const cv::Mat rgb = read_image_file((kMs2 / "left" / (std::string(frame) + "_rgb.png")).string());
    const cv::Mat thr = read_image_file((kMs2 / "left" / (std::string(frame) + "_thr.png")).string());
    const double aligned = edge_agreement(rgb, thr, constant_depth_map(ck, fk, thermal_from_color, 20));
    // The calibration misread: no translation, the translation negated, the inverse.
    const double no_offset = edge_agreement(rgb, thr, constant_depth_map(ck, fk, Rigid3(thermal_from_color.rotation, Eigen::Vector3d::Zero()), 20));
    const double negated =
        edge_agreement(rgb, thr, constant_depth_map(ck, fk, Rigid3(thermal_from_color.rotation, -thermal_from_color.translation), 20));
    const double inverted = edge_agreement(rgb, thr, constant_depth_map(ck, fk, thermal_from_color.inverse(), 20));
    std::printf("%s: edge agreement %.3f (no offset %.3f, negated %.3f, inverted %.3f)\n", frame, aligned, no_offset,
                negated, inverted);
    EXPECT_GT(aligned, 0.12);
    EXPECT_GT(aligned, 1.3 * no_offset) << no_offset;
    EXPECT_GT(aligned, 1.5 * negated) << negated;
    EXPECT_GT(aligned, 1.5 * inverted) << inverted;
  }
  fs::remove_all(out);
}

}  // namespace
}  // namespace mv
