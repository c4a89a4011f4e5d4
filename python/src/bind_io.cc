// python/src/bind_io.cc: recorded data (io/, sensor/point_cloud_io.h): point clouds as
// arrays, and KITTI, nuScenes and cloud-with-camera frames imported as scenes (the same
// importers as `modelview import`).
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "io/kitti_scene.h"
#include "io/nuscenes_scene.h"
#include "io/opencalib_scene.h"
#include "py_common.h"
#include "scene/scene.h"
#include "sensor/point_cloud_io.h"

namespace mv::py {
namespace {

pyb::dict cloud_arrays(PointCloud cloud) {
  auto owned = std::make_shared<PointCloud>(std::move(cloud));
  pyb::capsule owner(new std::shared_ptr<PointCloud>(owned), [](void* p) { delete static_cast<std::shared_ptr<PointCloud>*>(p); });
  pyb::dict d = cloud_views(*owned, owner);
  d["dropped_non_finite"] = owned->dropped_non_finite;
  d["cloud_from_sensor"] = owned->cloud_from_sensor;
  return d;
}

const std::vector<ModelEntry>* library_or_null(const pyb::object& library, std::vector<ModelEntry>& storage) {
  if (library.is_none()) return nullptr;
  storage = load_model_library(library.cast<std::string>());
  return &storage;
}

}  // namespace

void bind_io(pyb::module_& m) {
  m.def(
      "read_point_cloud",
      [](const std::string& path, std::size_t max_points) {
        CloudReadOptions o;
        o.max_points = max_points;
        o.validate();
        PointCloud cloud;
        {
          pyb::gil_scoped_release release;
          cloud = read_point_cloud(path, o);
        }
        return cloud_arrays(std::move(cloud));
      },
      pyb::arg("path"), pyb::arg("max_points") = CloudReadOptions{}.max_points,
      "A point cloud file (PCD, KITTI .bin, nuScenes .pcd.bin, PLY) as {points (n, 3) float32 metres in the\n"
      "cloud's frame, intensity (n,), ring (n,) or empty, time_s (n,) or empty, dropped_non_finite,\n"
      "cloud_from_sensor}; read-only views. InputError naming the file for a bad one.");
  m.def(
      "import_kitti",
      [](const std::string& dir, const std::string& frame, const std::string& scene_path, const pyb::object& library) {
        std::vector<ModelEntry> storage;
        const auto* lib = library_or_null(library, storage);
        pyb::gil_scoped_release release;
        return import_kitti_frame(dir, frame, scene_path, nullptr, lib);
      },
      pyb::arg("dir"), pyb::arg("frame"), pyb::arg("scene_path"), pyb::arg("library") = pyb::none(),
      "A KITTI object-detection frame (calib, image_2, velodyne, label_2 under dir) imported as modelview import\n"
      "does: writes scene_path (and each labelled vehicle's box as boxes/N_CLASS.obj beside it, or the library's\n"
      "model for its class when a library file is given) and returns the scene.");
  m.def(
      "import_nuscenes",
      [](const std::string& info_json, const std::string& scene_path, const pyb::object& library) {
        std::vector<ModelEntry> storage;
        const auto* lib = library_or_null(library, storage);
        pyb::gil_scoped_release release;
        return import_nuscenes_sample(info_json, scene_path, nullptr, lib);
      },
      pyb::arg("info_json"), pyb::arg("scene_path"), pyb::arg("library") = pyb::none(),
      "A nuScenes sample (its info JSON: the lidar sweep, six cameras, boxes) imported as import_kitti does.");
  m.def(
      "import_cloud_with_camera",
      [](const std::string& cloud, const std::string& image, const std::string& intrinsics_json,
         const std::string& extrinsic_json, const std::string& scene_path, bool unordered) {
        CloudCameraFiles f{cloud, image, intrinsics_json, extrinsic_json, unordered};
        pyb::gil_scoped_release release;
        return import_cloud_with_camera(f, scene_path);
      },
      pyb::arg("cloud"), pyb::arg("image"), pyb::arg("intrinsics_json"), pyb::arg("extrinsic_json"),
      pyb::arg("scene_path"), pyb::arg("unordered") = false,
      "A lidar sweep and a camera with OpenCalib-style intrinsics and extrinsic JSON as a scene.");
}

}  // namespace mv::py
