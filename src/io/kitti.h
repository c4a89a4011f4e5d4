// io/kitti.h
// The KITTI object benchmark's calibration (calib/*.txt) and labels (label_2/*.txt),
// as the devkit defines them (Geiger et al., "Are we ready for autonomous driving?",
// CVPR 2012; devkit_object/readme.txt).
//
// Frames: velo (the HDL-64E: +x forward, +y left, +z up), cam0 (the reference grey
// camera: +x right, +y down, +z forward), rect (cam0 rectified: rect = R0_rect cam0).
// Camera i's pixels come from rect through its 3x4 projection P_i: (u, v, 1) ~ P_i x_rect.
// Labels' boxes are in rect, metres. Pixels: KITTI's, origin at the top-left pixel's
// centre, like ModelView's.
#pragma once

#include <Eigen/Core>
#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "geometry/rigid3.h"

namespace mv {

struct KittiCalib {
  std::array<Eigen::Matrix<double, 3, 4>, 4> P;  // P0..P3: pixels of camera i from rect
  Eigen::Matrix3d R0_rect = Eigen::Matrix3d::Identity();
  Rigid3 cam0_from_velo;  // Tr_velo_to_cam
  Rigid3 velo_from_imu;   // Tr_imu_to_velo
  // rect from velo: R0_rect Tr_velo_to_cam (R0_rect is a rotation, so this is rigid).
  Rigid3 rect_from_velo() const;
  // The pixel of camera `camera` (0-3) for a point in velo; nullopt behind the camera.
  std::optional<Eigen::Vector2d> project_velo(int camera, const Eigen::Vector3d& p_in_velo) const;
};

// Throws InputError(name, "line N" or "<key>", ...) for a missing key (P0-P3, R0_rect,
// Tr_velo_to_cam; Tr_imu_to_velo is optional), a wrong count of numbers, a non-finite
// value or rotations that are not rotations.
KittiCalib parse_kitti_calib(std::string_view text, const std::string& name);
// The calibration as KITTI's calib/*.txt writes it: lines "P0: " .. "P3: " (12
// numbers, row-major 3x4), "R0_rect: " (9), "Tr_velo_to_cam: " and "Tr_imu_to_velo: "
// (12 each: [R | t] row-major), every number printed %.12e, the file ending in an
// empty line. parse_kitti_calib reads it back to within the 13 significant digits.
std::string format_kitti_calib(const KittiCalib& calib);

struct KittiObject {
  std::string type;          // Car, Van, Truck, Pedestrian, Person_sitting, Cyclist, Tram, Misc, DontCare
  double truncated = 0;      // 0 (in the image) .. 1 (leaving it)
  int occluded = 0;          // 0 visible, 1 partly, 2 largely, 3 unknown
  double alpha = 0;          // observation angle, radians
  Eigen::Vector4d box_2d = Eigen::Vector4d::Zero();  // left, top, right, bottom (pixels, camera 2)
  Eigen::Vector3d size_hwl = Eigen::Vector3d::Zero();  // height, width, length (metres)
  Eigen::Vector3d location = Eigen::Vector3d::Zero();  // bottom centre of the box, rect (metres)
  double rotation_y = 0;     // about rect's +y (down), radians; 0: the box's length along rect +x
  std::optional<double> score;  // results files only

  bool is_dont_care() const { return type == "DontCare"; }
  // The 3-D box's corners in rect: the four bottom ones (y = location.y) then the top.
  std::array<Eigen::Vector3d, 8> corners_in_rect() const;
};

// Throws InputError(name, "line N", ...) for a line of other than 15 or 16 fields or a
// value that is not a number.
std::vector<KittiObject> parse_kitti_labels(std::string_view text, const std::string& name);
// Labels as label_2/*.txt holds them, one object a line: type, then truncated, alpha,
// the 2-D box, h w l, location and rotation_y printed with `decimals` digits after
// the point (KITTI's files use 2; a simulator keeping exact truth uses more), the
// occlusion state as an integer, the score (when set) last.
std::string format_kitti_labels(const std::vector<KittiObject>& objects, int decimals = 2);
// KITTI's observation angle of a box in rect: rotation_y - atan2(x, z) of its
// location, wrapped into (-pi, pi] (the devkit's alpha).
double kitti_alpha(double rotation_y, const Eigen::Vector3d& location_in_rect);

}  // namespace mv
