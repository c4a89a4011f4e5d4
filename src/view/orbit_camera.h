// view/orbit_camera.h
// The two ways a ModelView display looks at a 3-D layer (paper §6.2, §6.1.1):
//
//  * OrbitCamera: the interactive viewer's camera. It circles a point of interest
//    (world frame W, metres) at a distance, an azimuth about the world +y (up) axis
//    and an elevation above the horizontal (x-z) plane:
//
//        eye = poi + distance * (sin(az) cos(el),  sin(el),  cos(az) cos(el))
//
//    so azimuth 0, elevation 0 puts the eye on the +z side of the point of interest
//    looking along -z; positive azimuth turns the eye counter-clockwise seen from
//    above (right-handed about +y); positive elevation looks down on the point.
//
//  * SensorCamera: a Pinhole (eq 2) at a given sensor_from_world, so a world point
//    rendered in this mode lands on the pixel eq 8 (p = O M_W,C P_W) gives. Used for
//    "model over image" overlays.
//
// Both are expressed as a virtual pinhole plus camera_from_world in the project's sensor
// convention (+X right, +Y down, +Z forward, x_in_cam = R x_in_world + t), so one
// formula, clip_from_world, turns either into the 4x4 matrix OpenGL wants. The returned
// clip matrix consumes sensor-frame coordinates directly (OpenGL's -z-forward eye frame
// never appears): clip.w = Z (depth along the optical axis, metres), and after the
// perspective divide NDC x = 2(u + 0.5)/w - 1, NDC y = 1 - 2(v + 0.5)/h, NDC z maps
// Z = near to -1 and Z = far to +1. With the viewport equal to the image size this
// puts pixel centre (u, v) at the centre of window pixel (u, h - 1 - v).
//
// Lens distortion is not represented: GPU rasterisation draws straight lines, so the
// 3-D layer uses the undistorted pinhole; overlays for distorted sensors must be
// projected to 2-D (mv::project) by the caller.
#pragma once

#include <Eigen/Core>
#include <variant>

#include "geometry/pinhole.h"
#include "geometry/rigid3.h"

namespace mv {

struct OrbitCamera {
  Eigen::Vector3d point_of_interest = Eigen::Vector3d::Zero();  // world, metres
  double azimuth = 0;                  // radians about world +y; see the header comment
  double elevation = 0;                // radians above the horizontal plane
  double distance = 10;                // eye to point of interest, metres (> 0)
  double vertical_fov = 0.7853981633974483;  // full vertical field of view, radians (45 deg)
  // Clipping planes as fractions of `distance`, so zooming keeps depth precision:
  // near = near_factor * distance, far = far_factor * distance (metres).
  double near_factor = 0.01;
  double far_factor = 1000;

  // Eye position in the world frame, metres.
  Eigen::Vector3d eye() const;
  // camera_from_world in the sensor convention (+X right, +Y down, +Z toward the point
  // of interest). World +y projects upward on screen for |elevation| < pi/2; the basis
  // stays well defined at the poles.
  Rigid3 camera_from_world() const;
  // The virtual pinhole for a viewport of width x height pixels: square pixels,
  // sv = su = (height / 2) / tan(vertical_fov / 2), optical axis at the image centre
  // (tu = (width - 1) / 2, tv = (height - 1) / 2), so the point of interest lands on the
  // centre of the viewport.
  Pinhole pinhole(int width, int height) const;
  double near_plane() const { return near_factor * distance; }  // metres
  double far_plane() const { return far_factor * distance; }    // metres

  // OpenGL-convention matrices for code that wants them (eye frame: +x right, +y up,
  // -z forward). gl_view() * x_in_world = x_in_gl_eye; gl_projection(aspect) is the
  // classic symmetric perspective (aspect = width / height).
  // gl_projection(w / h) * gl_view() equals clip_from_world(*this, w, h) (to rounding).
  Eigen::Matrix4d gl_view() const;
  Eigen::Matrix4d gl_projection(double aspect) const;
};

struct SensorCamera {
  Pinhole intrinsics;             // eq 2; distortion ignored (see header comment)
  Rigid3 sensor_from_world;       // x_in_sensor = R x_in_world + t, metres
  double near_plane = 0.5;        // metres along +Z
  double far_plane = 5000;        // metres along +Z
};

using Camera = std::variant<OrbitCamera, SensorCamera>;

// The 4x4 matrix taking homogeneous sensor-frame points (X, Y, Z, 1) (metres) to OpenGL
// clip coordinates for a pinhole drawn into a viewport the size of its image; see the
// header comment for the mapping. near, far: metres, 0 < near < far.
Eigen::Matrix4d clip_from_sensor(const Pinhole& k, double near_plane, double far_plane);

// clip_from_world for either camera drawn into a viewport of width x height pixels.
// A SensorCamera fills the viewport with its image (the caller picks a viewport with the
// image's aspect); an OrbitCamera adapts its pinhole to the viewport.
Eigen::Matrix4d clip_from_world(const Camera& camera, int viewport_width, int viewport_height);

// The clip matrix for a 2-D layer of a width x height image: pixel (u, v, 0, 1) (u right,
// v down, pixel centres at integers) to NDC, so [-0.5, width - 0.5] x [-0.5, height - 0.5]
// fills the viewport exactly.
Eigen::Matrix4d clip_from_image(int width, int height);

// A ray in the world frame (metres): origin + s * direction, s >= 0, |direction| = 1.
struct PickRay {
  Eigen::Vector3d origin;
  Eigen::Vector3d direction;
};
// The world ray through a viewport pixel (u right, v down, pixel centres at integers) of
// the given camera drawn into a width x height viewport; for picking a point of interest.
PickRay ray_through_pixel(const Camera& camera, const Eigen::Vector2d& pixel, int viewport_width, int viewport_height);

}  // namespace mv
