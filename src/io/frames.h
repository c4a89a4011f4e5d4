// io/frames.h
// What the recording importers share about frames: the vehicle frame's axes in the
// world's, and calibration matrices checked into rigid transforms.
#pragma once

#include <Eigen/Core>
#include <string>

#include "geometry/rigid3.h"

namespace mv {

// A vehicle's sensor frame (+x forward, +y left, +z up: KITTI's velodyne, nuScenes'
// ego frame, PJLab's lidar) in the world's model axes (+x forward, +y up, +z right):
// model/import.h's axis rule for up +z, forward +x.
Rigid3 world_from_forward_left_up();

// A calibration file's rotation r and translation t (metres) as a Rigid3, r
// re-orthonormalised. Throws InputError(file, key, ...) unless r is a rotation to
// `tolerance` (every element of R R^T - I; not a mirror) and t is within
// kMaxPoseTranslationM.
Rigid3 checked_rigid(const Eigen::Matrix3d& r, const Eigen::Vector3d& t, double tolerance, const std::string& file,
                     const std::string& key);

// A recording's frame id, which names its files: 1-32 letters, digits, '-' or '_'
// (so it cannot leave its folder). Throws InputError("<command line>", "--frame", ...).
void require_frame_id(const std::string& frame);

}  // namespace mv
