// io/nuscenes_scene.h
// One nuScenes sample as a ModelView scene: the six cameras and LIDAR_TOP (an HDL-32E)
// in a full rig, from the sample's info as mmdetection3d writes it (v1.x info, here as
// JSON: sample_info.json), and every vehicle box as a model at its annotated pose.
//
// Frames (docs/recordings.md, "nuScenes as a scene"):
//  - lidar: LIDAR_TOP's own (+x right, +y forward, +z up); the rig's platform;
//  - world W: the ego frame (+x forward, +y left, +z up at the rear axle) with
//    ModelView's model axes (+x forward, +y up, +z right);
//  - camera i: sensor_from_platform = (cam2ego)^-1 lidar2ego, the static calibration
//    chained exactly (the info's lidar2cam adds the ego motion between the sweep and
//    the exposure, up to 0.33 m here, which a rig's mounting does not have); its
//    pinhole = cam2img (nuScenes images are undistorted) and the image's size;
//  - boxes: [x, y, z, l, w, h, yaw] in the lidar frame, (x, y, z) the box's centre (this
//    info file's z is the gravity centre, not mmdetection3d's usual bottom: the
//    annotations' own lidar point counts agree only so), the length along
//    (cos yaw, sin yaw, 0); each becomes a box model centred in its frame.
#pragma once

#include <string>
#include <vector>

#include "scene/scene.h"

namespace mv {

struct NuScenesImportReport {
  std::size_t cameras = 0, points = 0, vehicles = 0, skipped_boxes = 0;
  std::vector<std::string> box_files;
};

// A box of the info file in the lidar frame (metres, radians), and its pose as
// world_from_model given the lidar's pose in the world.
struct NuScenesBox {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  double length = 0, width = 0, height = 0, yaw = 0;
  std::string label;          // the metainfo category: car, truck, bus, ...
  int lidar_points = -1;      // the annotation's num_lidar_pts, -1 when absent
  // The point (lidar frame) inside the box?
  bool contains(const Eigen::Vector3d& p_in_lidar) const;
};

// Reads `info_json` (the sample's info; paths in it relative to its folder) and writes
// `scene_path` with boxes/<n>_<label>.obj beside it for each vehicle (car, truck, bus,
// trailer, construction_vehicle), or the model of `library` for its class
// (vehicle_model, io/box_models.h). Throws InputError naming the file and key for a
// malformed info file or a missing image or sweep.
Scene import_nuscenes_sample(const std::string& info_json, const std::string& scene_path,
                             NuScenesImportReport* report = nullptr, const std::vector<ModelEntry>* library = nullptr);
// The boxes of an info file (all categories), for tests and tools.
std::vector<NuScenesBox> nuscenes_boxes(const std::string& info_json);

}  // namespace mv
