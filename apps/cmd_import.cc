// `modelview import kitti DIR --frame ID`: a recording as a scene (docs/recordings.md).
#include <chrono>
#include <filesystem>
#include <iostream>
#include <memory>

#include "apps/commands.h"
#include "geometry/error.h"
#include "io/kitti_scene.h"
#include "io/ms2_scene.h"
#include "io/nuscenes_scene.h"
#include "io/opencalib_scene.h"

namespace mv::app {

Command add_import_command(CLI::App& modelview) {
  struct Args {
    std::string dir, frame = "000000", out, info, nu_out, pcd_out, ms2_out, library;
    CloudCameraFiles cloud;
    Ms2Frame ms2;
  };
  auto a = std::make_shared<Args>();
  CLI::App* import = modelview.add_subcommand("import", "Write a scene for a recording (KITTI, nuScenes, a cloud with a camera, MS2 colour and thermal)");
  import->require_subcommand(1);
  CLI::App* kitti = import->add_subcommand(
      "kitti", "A KITTI object-benchmark frame: camera 2, the HDL-64E sweep, the calibration and the labelled vehicles");
  kitti->add_option("dir", a->dir, "the KITTI object folder (with calib/, image_2/, velodyne/, label_2/, or training/)")
      ->required();
  kitti->add_option("--frame", a->frame, "the frame id")->capture_default_str();
  kitti->add_option("--out", a->out, "the scene file to write (default out/kitti-<frame>/scene.yaml)");
  const char* library_help = "a model library (docs/scene-format.md): each vehicle's model is the library's for its class, "
                             "fitted to the box (default: boxes)";
  kitti->add_option("--library", a->library, library_help);
  CLI::App* nuscenes = import->add_subcommand(
      "nuscenes", "A nuScenes sample from its mmdetection3d info (JSON): six cameras, LIDAR_TOP, the vehicle boxes");
  nuscenes->add_option("info", a->info, "the sample's info file (JSON; its image and sweep files beside it)")->required();
  nuscenes->add_option("--out", a->nu_out, "the scene file to write (default out/nuscenes/scene.yaml)");
  nuscenes->add_option("--library", a->library, library_help);
  CLI::App* pcd = import->add_subcommand(
      "pcd", "A point cloud and a camera image with OpenCalib calibration files (PJLab's SensorsCalibration); also `import ply`");
  pcd->alias("ply");
  pcd->add_option("cloud", a->cloud.cloud, "the cloud (.pcd, .ply, KITTI .bin, nuScenes .pcd.bin)")->required();
  pcd->add_option("--image", a->cloud.image, "the camera's image")->required();
  pcd->add_option("--intrinsics", a->cloud.intrinsics_json, "the camera's intrinsics JSON (cam_K, cam_dist)")->required();
  pcd->add_option("--extrinsic", a->cloud.extrinsic_json, "the lidar-to-camera extrinsic JSON (sensor_calib, 4x4)")->required();
  pcd->add_option("--out", a->pcd_out, "the scene file to write (default out/cloud/scene.yaml)");
  pcd->add_flag("--unordered", a->cloud.unordered,
                "the cloud has no scan order (fused, solid-state, stereo): unordered points, not a spinning lidar's sweep");
  CLI::App* ms2 = import->add_subcommand(
      "ms2", "A KAIST MS2 frame: the rectified colour camera and the 16-bit thermal camera of one side, calibration chained");
  ms2->add_option("dir", a->ms2.dir, "the folder holding left/ and right/ (<frame>_rgb.png, <frame>_thr.png)")->required();
  ms2->add_option("--frame", a->ms2.frame, "the frame id")->capture_default_str();
  ms2->add_option("--side", a->ms2.side, "left or right")->capture_default_str();
  ms2->add_option("--calib", a->ms2.calib, "the calibration: NumPy's text dump of calib.npy (default DIR/calib.txt)");
  ms2->add_option("--out", a->ms2_out, "the scene file to write (default out/ms2-<frame>/scene.yaml)");
  return {import, [a, nuscenes, pcd, ms2] {
            std::vector<ModelEntry> library;
            if (!a->library.empty()) library = load_model_library(a->library);
            const std::vector<ModelEntry>* lib = a->library.empty() ? nullptr : &library;
            if (ms2->parsed()) {
              if (a->ms2.calib.empty()) a->ms2.calib = (std::filesystem::path(a->ms2.dir) / "calib.txt").string();
              const std::string out = a->ms2_out.empty() ? "out/ms2-" + a->ms2.frame + "/scene.yaml" : a->ms2_out;
              std::error_code ec;
              std::filesystem::create_directories(std::filesystem::path(out).parent_path(), ec);
              Ms2ImportReport r;
              import_ms2_frame(a->ms2, out, &r);
              std::cout << "wrote " << out << ": colour " << r.color_width << "x" << r.color_height << ", thermal "
                        << r.thermal_width << "x" << r.thermal_height << " (its centre at " << r.thermal_in_color.transpose()
                        << " m in the colour camera's frame), rig mode full\n";
              return 0;
            }
            if (pcd->parsed()) {
              const std::string out = a->pcd_out.empty() ? "out/cloud/scene.yaml" : a->pcd_out;
              std::error_code ec;
              std::filesystem::create_directories(std::filesystem::path(out).parent_path(), ec);
              CloudImportReport r;
              import_cloud_with_camera(a->cloud, out, &r);
              std::cout << "wrote " << out << ": a camera (" << r.image_width << "x" << r.image_height << ") and a cloud of "
                        << r.points << " points, rig mode full" << (r.note.empty() ? "" : "; note: " + r.note) << "\n";
              return 0;
            }
            if (nuscenes->parsed()) {
              const std::string out = a->nu_out.empty() ? "out/nuscenes/scene.yaml" : a->nu_out;
              std::error_code ec;
              std::filesystem::create_directories(std::filesystem::path(out).parent_path(), ec);
              const auto t0 = std::chrono::steady_clock::now();
              NuScenesImportReport r;
              import_nuscenes_sample(a->info, out, &r, lib);
              const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
              std::cout << "wrote " << out << " (" << ms << " ms): cameras " << r.cameras << ", lidar sweep of " << r.points
                        << " points, " << r.vehicles << " vehicles as models (" << r.skipped_boxes
                        << " other boxes skipped), rig mode full\n";
              return 0;
            }
            const std::string out = a->out.empty() ? "out/kitti-" + a->frame + "/scene.yaml" : a->out;
            std::error_code ec;
            std::filesystem::create_directories(std::filesystem::path(out).parent_path(), ec);
            const auto t0 = std::chrono::steady_clock::now();
            KittiImportReport r;
            const Scene s = import_kitti_frame(a->dir, a->frame, out, &r, lib);
            const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
            std::cout << "wrote " << out << " (" << ms << " ms): cameras 1, lidar sweep of " << r.points << " points, "
                      << r.vehicles << " labelled vehicles as models (" << r.skipped_labels
                      << " other labels skipped), rig mode full\n";
            for (const std::string& f : r.box_files) std::cout << "  box " << f << "\n";
            (void)s;
            return 0;
          }};
}

}  // namespace mv::app
