// model/model.h
// CAD object models as a boundary representation (paper §3.3, §5.2): (V)ertices
// bound (E)dges, edges bound planar (F)aces, faces belong to (S)urfaces — the parts
// of the vehicle (hull, turret, engine deck, wheels), each with a material.
//
// Model frame (= the paper's world frame W): origin at the model centre (the centre
// of its axis-aligned bounding box), +y up, +x forward (the vehicle's nose), +z to
// the vehicle's right; metres. A vehicle standing on flat ground therefore has its
// lowest point at y = -size().y() / 2.
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

namespace mv {

// What a part does thermally, for the FLIR simulation. The numbers a simulator
// needs derive from these (sim/ owns the physics).
enum class ThermalRole {
  passive,       // plain armour or body: follows air temperature and solar load
  engine,        // engine deck or bonnet: heated from inside
  exhaust,       // exhaust outlet: hottest
  running_gear,  // tracks, wheels, road wheels: warm from friction
  glass,         // windows: cold-looking (low emissivity)
};

struct Material {
  Eigen::Vector3d albedo{0.3, 0.32, 0.25};  // diffuse reflectance, linear RGB in [0, 1]
  ThermalRole thermal_role = ThermalRole::passive;
  double emissivity = 0.9;           // [0, 1]
  double solar_absorptivity = 0.7;   // [0, 1]: fraction of sunlight heating the part
  double internal_heat_k = 0.0;      // kelvin above ambient from internal heat sources
  bool operator==(const Material&) const = default;
};

// The materials ModelView gives a part of each thermal role when the model file
// says no more (the built-ins, BRL-CAD regions): linear-RGB albedo of olive paint,
// engine +30 K, exhaust +80 K, running gear +10 K above the hull, glass of low
// emissivity (it mirrors the cold sky in the thermal band).
Material typical_material(ThermalRole role);

// A named part of the model.
struct Surface {
  std::string name;  // "hull", "turret", "engine_deck", "tracks", ...
  Material material;
};

// A planar face: one or more coplanar triangles that merged into one face of the BREP.
struct Face {
  std::vector<std::array<int, 3>> triangles;  // vertex indices, counter-clockwise seen from outside
  std::vector<int> boundary_vertices;         // vertex indices of the face's outer loop, in order
                                              // (counter-clockwise seen from outside)
  Eigen::Vector3d normal = Eigen::Vector3d::UnitY();  // unit outward normal, model frame
  double offset = 0;                          // plane: normal . x = offset (metres)
  int surface = 0;                            // index into Model::surfaces
  double area = 0;                            // square metres
};

// A model edge: a segment between two faces (a crease) or on one face only (a boundary).
struct Edge {
  int v0 = 0, v1 = 0;  // vertex indices
  int face_a = -1;     // a face on one side
  int face_b = -1;     // the face on the other side, or -1 for a boundary edge
  bool is_boundary() const { return face_b < 0; }
};

struct Model {
  std::string name;
  std::vector<Eigen::Vector3d> vertices;  // model frame, metres
  std::vector<Face> faces;
  std::vector<Edge> edges;  // only real model edges: internal triangle edges of merged faces are absent
  std::vector<Surface> surfaces;

  // Axis-aligned bounds of `vertices` (model frame, metres); zero for an empty model.
  Eigen::Vector3d bbox_min() const;
  Eigen::Vector3d bbox_max() const;
  Eigen::Vector3d size() const { return bbox_max() - bbox_min(); }
  std::size_t triangle_count() const;  // over all faces
};

}  // namespace mv
