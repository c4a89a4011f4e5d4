// io/ms2_scene.h
// The KAIST MS2 (Multi-Spectral Stereo) rig: a frame's rectified colour camera and
// its 16-bit radiometric thermal camera as a scene in full rig mode, the calibration
// chained exactly (docs/recordings.md, "MS2: colour and thermal").
//
// MS2's calibration is NumPy's text dump of calib.npy: blocks "NAME:" followed by a
// matrix in NumPy's bracketed print ("[[a b c]\n [d e f]]"). Every extrinsic is given
// from the left NIR camera: x_rgb = R_nir2rgb x_nir + T_nir2rgb (millimetres), the same
// for thr, and each stereo pair's right camera is x_R = R_xR x_L + T_xR from its left
// one (rectified: R = I, T = (-baseline, 0, 0)).
//
// Frames:
//  - platform P = the left NIR camera (+x right, +y down, +z forward), the
//    calibration's reference;
//  - world W = P with the model axes (+x forward, +y up, +z right);
//  - "color" (rgb<side>, its image <side>/<frame>_rgb.png) and "thermal" (thr<side>,
//    <side>/<frame>_thr.png, raw 16-bit counts): sensor_from_platform chained as above,
//    pinholes from K (no distortion: the images are rectified).
#pragma once

#include <Eigen/Core>
#include <map>
#include <string>
#include <string_view>

#include "scene/scene.h"

namespace mv {

// The dump's matrices by name. Throws InputError(name, "line N" or "<NAME>", ...) for
// text that is not such a dump: a block without a matrix, rows of different lengths,
// a value that is not a finite number, a name given twice, more than 256 blocks or a
// matrix larger than 16 x 16.
std::map<std::string, Eigen::MatrixXd> parse_ms2_calib(std::string_view text, const std::string& name);

struct Ms2Frame {
  std::string dir;              // holding left/ and right/
  std::string frame = "000011";  // the frame id: <side>/<frame>_rgb.png, _thr.png
  std::string side = "left";    // left or right
  std::string calib;            // the calibration dump
};

struct Ms2ImportReport {
  int color_width = 0, color_height = 0, thermal_width = 0, thermal_height = 0;
  Eigen::Vector3d thermal_in_color = Eigen::Vector3d::Zero();  // the thermal camera's centre in the colour frame (metres)
};

// Writes `scene_path` and returns the scene. Throws InputError naming the file and key
// for anything missing or malformed (a missing matrix, a wrong shape, a non-rotation).
Scene import_ms2_frame(const Ms2Frame& frame, const std::string& scene_path, Ms2ImportReport* report = nullptr);

}  // namespace mv
