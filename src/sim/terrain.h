// sim/terrain.h
// Procedural ground: a seeded height field of gentle rolling terrain (about 1-2 m of
// relief over 500 m) with surface types (grass, dirt, gravel), levelled on flat
// patches where vehicles stand.
//
// Site frame S: +x east, +y up, +z south, metres (sim/sun.h). The field covers the
// square |x|, |z| <= half_size_m as a regular grid of `spacing_m`; each grid cell is
// two triangles split along the diagonal from (x0, z0) to (x1, z1), and height()
// interpolates exactly on those triangles, so a point at height() lies on the mesh.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "geometry/rigid3.h"
#include "raycast/ray_scene.h"
#include "sim/random.h"

namespace mv {

enum class TerrainType : std::uint8_t { grass = 0, dirt = 1, gravel = 2 };
const char* to_string(TerrainType t);

struct TerrainOptions {
  double half_size_m = 350;  // the field spans [-half_size_m, half_size_m] in site x and z
  double spacing_m = 2.5;    // grid spacing
  double relief_m = 1.5;     // scale of the rolling ground: heights stay within about +-relief_m
};

// A disc of level ground (in the site x-z plane) under a vehicle: within radius_m the
// height is the field's height at the centre; it blends back to the field over blend_m.
struct FlatPatch {
  Eigen::Vector2d centre_xz = Eigen::Vector2d::Zero();  // site x, z (metres)
  double radius_m = 6;
  double blend_m = 12;
};

class Terrain {
 public:
  // Heights are shifted so that the first patch (if any) lies at y = 0.
  Terrain(std::uint64_t seed, const TerrainOptions& options, const std::vector<FlatPatch>& patches);

  // Height of the ground mesh at site (x, z), metres; clamped to the field's edge outside it.
  double height(double x, double z) const;
  // Smooth unit up-facing normal for shading (vertex normals interpolated bilinearly), site frame.
  Eigen::Vector3d normal(double x, double z) const;
  // Surface type at site (x, z) (a smooth seeded field, thresholded).
  TerrainType type(double x, double z) const;
  // Fine albedo texture factor around 1 (0.75..1.25) at site (x, z), for the colour camera.
  double texture(double x, double z) const;

  // normal(), type() and texture() at once (one grid look-up; what the shaders use).
  struct Point {
    Eigen::Vector3d normal;
    TerrainType type;
    double texture;
  };
  Point at(double x, double z) const;
  // What the simulator's shaders need, with one grid look-up: normal() (not at()'s
  // normal: the two interpolate differently), at()'s type and texture.
  Point shading_point(double x, double z) const;
  // The same with a per-caller memo (one per thread) of the last texture lattice cell:
  // cheaper for runs of nearby points, such as the hits of one pixel packet.
  struct ShadingCache {
    sim::NoiseCell fine;
  };
  Point shading_point(double x, double z, ShadingCache& cache) const;

  // The ground as a mesh in the frame F given by f_from_site (e.g. the world frame W):
  // object id 0, surface id 0, face id = cell index.
  TriangleMesh mesh(const Rigid3& f_from_site) const;

  const TerrainOptions& options() const { return options_; }
  int vertices_per_side() const { return n_; }
  bool contains(double x, double z) const;

 private:
  double grid_height(int i, int j) const { return heights_[static_cast<std::size_t>(j) * n_ + i]; }
  // Cell coordinates of (x, z): integer cell and fraction, clamped to the grid.
  void locate(double x, double z, int& i, int& j, double& fx, double& fz) const;

  TerrainOptions options_;
  std::uint64_t texture_key_fine_, texture_key_coarse_;
  int n_ = 0;  // vertices per side
  std::vector<float> heights_;           // n_ x n_, row j (z) major
  std::vector<Eigen::Vector3f> normals_;  // per vertex
  std::vector<float> type_field_;         // per vertex, thresholded by type()
  std::vector<float> coarse_texture_;     // per vertex: the 3 m texture octave, tabulated
};

}  // namespace mv
