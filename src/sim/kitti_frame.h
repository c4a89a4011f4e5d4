// sim/kitti_frame.h
// Simulated frames in the KITTI object benchmark's layout (velodyne/, image_2/,
// calib/, label_2/ + truth/), with exact truth: an ego vehicle carrying an
// HDL-64E-like spinning lidar (sim/lidar.h) and KITTI's camera 2 on flat ground,
// target vehicles 5-50 m around it. `modelview import kitti DIR --frame ID` reads the
// frames back (io/kitti_scene.h).
//
// Frames (metres; docs/simulation.md, "KITTI-format frames"):
//   W: the world of the KITTI importer: the lidar's origin with model axes (+x forward
//      = velo +x, +y up = velo +z, +z right = velo -y): W = world_from_velo() velo;
//   velo (+x forward, +y left, +z up) 1.73 m above the ground, level: the ground is
//      W's plane y = -lidar_height_m;
//   cam0, rect, cam2 as the KITTI devkit: R0_rect a small rotation like KITTI's, and
//      Tr_velo_to_cam = [R0_rect^T perm | t] so that rect is exactly level (rect +y =
//      down): the lidar 0.27 m behind and 0.08 m above cam0 (KITTI's placement).
// A vehicle's model frame is model.h's (+x nose, +y up, +z right, origin the bounding
// box centre), as the importer's box models: its label is exact (6 decimals).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "io/kitti.h"
#include "sim/lidar.h"
#include "sim/options.h"
#include "sim/render.h"

namespace mv {

// Where a target vehicle stands, in the velo frame's ground plane.
struct KittiPlacement {
  double forward_m = 15, left_m = 0;  // its centre's velo x and y
  double yaw_rad = 0;                 // its nose from velo +x toward +y (counter-clockwise seen from above)
  std::string type;                   // KITTI type written; empty: kitti_type_for(model)
};

struct KittiSimOptions {
  // seed, vehicles (models: built-in or files), time of day, day, latitude, the ego's
  // compass bearing (bearing_rad: where velo +x points), terrain, clutter and the
  // colour camera's noise and antialiasing. Its range_m, heading_rad and mast height
  // are unused; the terrain is made flat (relief 0).
  SimOptions sim = default_sim();
  std::vector<KittiPlacement> placements{KittiPlacement{}};  // one per sim.vehicles entry
  double lidar_height_m = 1.73;
  LidarOptions lidar;
  LidarReturn written_return = LidarReturn::first;  // which return velodyne/*.bin holds

  static SimOptions default_sim();
  // Throws InputError(source, key, ...): sim options (validate), lidar options, one
  // placement per vehicle, each 4-60 m from the lidar, a known KITTI type.
  void validate(const std::string& source = "<simulate>") const;
};

// The KITTI type for a vehicle model: its name when it says Car, Van, Truck or Tram
// (any case: "truck", "my_van.obj"), else by its bounding box: length <= 5.5 m and
// height <= 1.8 m a Car, length <= 6 m a Van (the built-in apc), else a Truck.
std::string kitti_type_for(const Model& model);

// The calibration every simulated frame carries (KITTI's 2011_09_26 intrinsics).
KittiCalib simulated_kitti_calib();

struct KittiVehicleTruth {
  std::string name, type;
  Eigen::Vector3d size = Eigen::Vector3d::Zero();  // model bounding box: length (x), height (y), width (z)
  Rigid3 world_from_model;
  bool labelled = false;      // in label_2 (seen by camera 2)
  KittiObject label;          // as written when labelled
  std::size_t image_pixels = 0;   // camera-2 mask pixels of this vehicle
  double occluded_fraction = 0;   // of its unoccluded in-image pixels, the share hidden
  std::size_t lidar_points = 0;   // written points whose return is this vehicle
};

struct KittiSimFrame {
  KittiSimOptions options;
  KittiCalib calib;
  SimWorld world;       // W as above; rig: "cam2" (color, the platform = velo) and "velo"
  std::vector<Model> models;
  std::size_t cam2 = 0, velo = 1;  // indices into world.rig
  ColorRender image;    // camera 2, 1242 x 375
  LidarRender lidar;
  PointCloud cloud;     // the written return, measured, lidar frame, KITTI order
  std::vector<int> cloud_object_ids;  // per cloud point
  std::vector<KittiVehicleTruth> vehicles;
  double seconds_world = 0, seconds_lidar = 0, seconds_image = 0;  // wall time of each step
};

// Builds and renders one frame (models: one per options.sim.vehicles entry, e.g.
// load_vehicle_models(options.sim)). Throws InputError(source, ...) for invalid
// options or vehicles that overlap each other or the ego vehicle.
KittiSimFrame simulate_kitti_frame(const KittiSimOptions& options, std::vector<Model> models,
                                   const std::string& source = "<simulate>");

// The options of frame `index` of a data set from `base`: seed, vehicle (cycling the
// built-ins unless base names a model file), the primary's range 5-50 m within +-30
// degrees of straight ahead, any yaw, 0-2 more built-in vehicles 5-50 m anywhere
// around, time 07:00-17:00 and the ego's bearing vary by hash of (base seed, index).
KittiSimOptions kitti_dataset_frame_options(const KittiSimOptions& base, int index);

// "000042". Throws InputError for an index outside [0, 999999].
std::string kitti_frame_id(int index);

// Writes dir/velodyne/ID.bin, image_2/ID.png, calib/ID.txt, label_2/ID.txt and
// truth/ID.json (folders made as needed), each atomically; `inputs` (model files)
// are never overwritten (InputError before anything is written).
void write_kitti_frame(const KittiSimFrame& frame, const std::string& dir, const std::string& id,
                       const std::vector<std::string>& inputs = {});

}  // namespace mv
