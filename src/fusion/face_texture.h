// fusion/face_texture.h
// Image over model (paper §6.1.2, eq 9-12): a face-specific 2-D frame that maps
// between points on a planar model face and points in a sensor image.
//
// Three face vertices P_o, P_1, P_2 give the face basis (eq 9) U_M = P_1 - P_o,
// V_M = P_2 - P_o, and their projections give the image basis (eq 10)
// U_c = p_1 - p_o, V_c = p_2 - p_o (p = O_c M_{W,c} P, eq 8).
// Reading of eq 11-12 (the paper writes the dot products loosely): a point P on the
// face has face coordinates (a, b) with P - P_o = a U_M + b V_M, found with the dual
// basis of (U_M, V_M) in the face plane (U_M and V_M need not be orthogonal); then
//   p = p_o + a U_c + b V_c                                               (eq 11)
// and back, (a, b) solves p - p_o = a U_c + b V_c, and
//   P = P_o + a U_M + b V_M                                               (eq 12).
// The two are exact inverses. Eq 11 is the affine map that agrees with the true
// perspective projection at the three basis vertices; across a face a few metres wide
// at 100 m it differs from it by well under a pixel.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "geometry/pinhole.h"
#include "geometry/rigid3.h"

namespace mv {

struct FaceBasis {
  Eigen::Vector3d p_o, u_m, v_m;  // world frame, metres (eq 9)
  Eigen::Vector2d q_o, u_c, v_c;  // image pixels (eq 10)
};

// Picks P_o, P_1, P_2 among `face_vertices` (world frame) to make the face basis as
// far from collinear as possible, and projects them with `sensor_from_world` and
// `sensor`. Empty when the face is degenerate (its best basis has |U_M x V_M| <
// 1e-9 |U_M||V_M|, or the image basis is likewise collinear — the "co-linear (or
// nearly so)" case of §6.1.2), or a basis vertex is behind the sensor.
std::optional<FaceBasis> make_face_basis(const std::vector<Eigen::Vector3d>& face_vertices,
                                         const Rigid3& sensor_from_world, const Pinhole& sensor);

// Eq 11: image point (pixels) of a point P on the face (world frame, metres).
Eigen::Vector2d face_to_image(const FaceBasis& basis, const Eigen::Vector3d& p_in_world);
// Eq 12: point on the face (world frame) for an image point (pixels).
Eigen::Vector3d image_to_face(const FaceBasis& basis, const Eigen::Vector2d& pixel);

}  // namespace mv
