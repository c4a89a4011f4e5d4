// match/lidar_scene_fit.h
// `modelview match` on a scene whose range sensor is a lidar (a spinning lidar or
// unordered points: KITTI, nuScenes, PCD/PLY imports, simulated KITTI frames): every
// model is fitted to the lidar's points alone (match/lidar_fit.h), each from its own
// start. After the fits, each colour camera's extrinsic can be aligned to the fitted
// vehicles' outlines (align_cameras_to_fits, match/outline_alignment.h), shared by
// every vehicle that camera sees. The cameras do not enter the pose search, nor is
// there one joint search over the poses and the extrinsic (issue 15).
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "match/lidar_fit.h"
#include "match/outline_alignment.h"
#include "match/run_match.h"
#include "scene/scene.h"

namespace mv {

// The index (into scene.sensors) of the scene's first range sensor when it is a lidar
// (a spinning lidar or unordered points), else none; has_lidar: whether there is one
// (then match works through this).
std::optional<std::size_t> lidar_of(const Scene& scene);
bool has_lidar(const Scene& scene);

// The first lidar's points in the world frame (metres) and the lidar's origin there.
// Throws InputError for a scene without a lidar or without its data.
struct LidarInWorld {
  std::vector<Eigen::Vector3f> points;
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
};
LidarInWorld lidar_in_world(const Scene& scene, const SceneData& data);

struct LidarModelFit {
  std::string model;                 // ModelEntry::name
  Rigid3 start;                      // world_from_model the search began from
  LidarFitResult fit;
  std::optional<Rigid3> truth;       // the scene's truth for this model, when it has one
  GroundPoseError error;             // against the truth, when it has one
};

// Every model of `scene`: start from its scene pose (MatchInit::pose), its truth
// (truth), or its truth moved by +-1 m horizontally and +-15 deg of heading at random
// (perturb; seeded with `seed` and the model's index), or where the model's screen
// fits best among the lidar's vehicle candidates (detect; match/recognize.h; each
// candidate given to one model, in the scene's order; a model without one starts from
// its scene pose). Throws InputError for a scene
// without a lidar or its data, or init `headings` / `truth` where there is no truth.
std::vector<LidarModelFit> fit_scene_to_lidar(const Scene& scene, MatchInit init, std::uint64_t seed,
                                              const LidarFitOptions& options = {});
// The same on the scene's data already loaded (load_scene_data), for a caller that
// needs it again (align_cameras_to_fits).
std::vector<LidarModelFit> fit_scene_to_lidar(const Scene& scene, const SceneData& data, MatchInit init, std::uint64_t seed,
                                              const LidarFitOptions& options = {});

// The scene with each model at its fitted pose (the truth kept).
Scene with_fitted_poses(Scene scene, const std::vector<LidarModelFit>& fits);

struct CameraAlignment {
  std::string camera;                   // RigSensor::name
  std::size_t sensor = 0;               // index into scene.sensors
  std::vector<std::string> vehicles;    // the fitted models it was aligned to
  Rigid3 start;                         // the scene's extrinsic (camera_from_lidar)
  OutlineAlignmentResult result;        // the aligned one: result.camera_from_lidar
  ExtrinsicError change;                // aligned against the scene's
  std::optional<ExtrinsicError> error;  // aligned against the truth's, when the scene has it
  std::optional<ExtrinsicError> start_error;  // the scene's against the truth's
  std::string skipped;                  // why the camera was not aligned (then the rest is unset)
};

// Whether a fit's pose can anchor a camera's alignment: its verdict is "matched". A
// "no match" pose is its start (too few points); an "ambiguous" one may be turned 180
// degrees, whose outline differs enough to turn the camera: on simulated three-vehicle
// KITTI frames (seed 4), two flipped fits kept as anchors turned it 0.25 and 0.8 deg.
bool anchors_alignment(const LidarFitConfidence& confidence);

// Every colour pinhole camera with an image that sees at least one fitted vehicle that
// anchors_alignment (its centre in the image, 3 m or more ahead) aligned from the scene's extrinsic to those
// vehicles' outlines at their fitted poses (lidar frame: the scene's first lidar). A
// camera whose outlines are too few is reported with `skipped` set.
std::vector<CameraAlignment> align_cameras_to_fits(const Scene& scene, const SceneData& data, const std::vector<LidarModelFit>& fits,
                                                   const OutlineAlignmentOptions& options = {});

// The scene with each aligned camera's sensor_from_platform replaced (the lidar's kept).
Scene with_aligned_cameras(Scene scene, const std::vector<CameraAlignment>& alignments);

}  // namespace mv
