// io/kitti_scene.h
// One frame of the KITTI object benchmark as a ModelView scene: camera 2 and the
// HDL-64E in a full rig, the calibration chained exactly, and every labelled vehicle
// as a model at its labelled pose (the truth).
//
// Frames (docs/recordings.md, "KITTI as a scene"):
//  - world W: the lidar's origin with ModelView's model axes: +x forward (velo +x),
//    +y up (velo +z), +z right (velo -y);
//  - platform P = the lidar (velo frame), so platform_from_world = velo_from_world;
//  - cam2: sensor_from_platform = cam2_from_velo = T(t2) R0_rect Tr_velo_to_cam, where
//    P2 = K2 [I | t2]; its pinhole is K2 (su, sv, tu, tv) and the image's size;
//  - each labelled box: a model whose frame is the box's (+x the nose, +y up, +z
//    right; origin its centre).
#pragma once

#include <string>
#include <vector>

#include "io/kitti.h"
#include "scene/scene.h"

namespace mv {

// The files of one frame under a KITTI object folder (`dir` holding calib/, image_2/,
// velodyne/ and label_2/, or a folder whose training/ does). Throws InputError(dir,
// ...) naming the first one missing (label_2 is optional).
struct KittiFrameFiles {
  std::string calib, image, velodyne, label;  // label empty when the frame has none
};
KittiFrameFiles kitti_frame_files(const std::string& dir, const std::string& frame);

// The fixed rotation between the world (model axes) and the velo frame.
Rigid3 world_from_velo();
// cam2_from_velo from a calibration (see above), and camera i's pinhole K_i.
Rigid3 camera_from_velo(const KittiCalib& calib, int camera);
Pinhole camera_pinhole(const KittiCalib& calib, int camera, int width, int height);
// A labelled box's pose: world_from_model with the model frame described above.
Rigid3 world_from_box(const KittiCalib& calib, const KittiObject& box);

struct KittiImportReport {
  std::size_t points = 0, vehicles = 0, skipped_labels = 0;  // skipped: DontCare, people, Misc
  std::vector<std::string> box_files;  // the OBJ files written, one per vehicle
};

// Writes `scene_path` (and, beside it, boxes/<n>_<class>.obj: each labelled vehicle's
// 3-D box as a closed mesh, in metres, centred), and returns the scene. Vehicles are
// the classes Car, Van, Truck and Tram. Data paths are written absolute. Throws
// InputError naming the file for any unreadable or malformed input; the output must
// not be one of the inputs.
// With a `library`, each vehicle's model is the library's for its class (vehicle_model,
// io/box_models.h) rather than a box.
Scene import_kitti_frame(const std::string& dir, const std::string& frame, const std::string& scene_path,
                         KittiImportReport* report = nullptr, const std::vector<ModelEntry>* library = nullptr);

}  // namespace mv
