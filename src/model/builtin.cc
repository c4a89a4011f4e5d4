#include "model/builtin.h"

#include <Eigen/Geometry>
#include <cmath>
#include <stdexcept>

#include "geometry/error.h"
#include "model/import.h"

namespace mv {
namespace {

// Materials (model.h typical_material). Albedos are linear RGB: olive drab paint is
// dark (about 0.2), rubber and track steel darker still.
Material paint() { return typical_material(ThermalRole::passive); }
Material engine() { return typical_material(ThermalRole::engine); }
Material exhaust() { return typical_material(ThermalRole::exhaust); }
Material running_gear() { return typical_material(ThermalRole::running_gear); }
Material glass() { return typical_material(ThermalRole::glass); }

// Builds vehicles from closed convex prisms in a "ground" frame: +x forward, +y up,
// +z right, ground at y = 0; build_brep + recentre then move the origin to the
// bounding-box centre (model.h).
class Builder {
 public:
  int surface(std::string name, const Material& m) {
    surfaces_.push_back({std::move(name), m});
    return static_cast<int>(surfaces_.size()) - 1;
  }

  // A right prism: the convex polygon `profile` (counter-clockwise in (u, v)) placed
  // at origin + p.x u + p.y v and extruded by `length` along w = u x v.
  void prism(int s, const std::vector<Eigen::Vector2d>& profile, const Eigen::Vector3d& origin,
             const Eigen::Vector3d& u, const Eigen::Vector3d& v, double length) {
    const std::size_t n = profile.size();
    // The fan caps below are only right for convex counter-clockwise outlines; a
    // wrong outline is a bug in this file, not bad user input.
    for (std::size_t i = 0; i < n; ++i) {
      const Eigen::Vector2d a = profile[(i + 1) % n] - profile[i];
      const Eigen::Vector2d b = profile[(i + 2) % n] - profile[(i + 1) % n];
      if (a.x() * b.y() - a.y() * b.x() <= 0) throw std::logic_error("builtin prism profile is not convex CCW");
    }
    const Eigen::Vector3d w = u.cross(v).normalized() * length;
    const int base = static_cast<int>(positions_.size());
    for (const auto& p : profile) positions_.push_back(origin + p.x() * u + p.y() * v);
    for (const auto& p : profile) positions_.push_back(origin + p.x() * u + p.y() * v + w);
    const int top = base + static_cast<int>(n);
    for (int i = 1; i + 1 < static_cast<int>(n); ++i) {
      add(s, {base, base + i + 1, base + i});  // cap at w = 0 faces -w
      add(s, {top, top + i, top + i + 1});     // cap at w = length faces +w
    }
    for (int i = 0; i < static_cast<int>(n); ++i) {
      const int j = (i + 1) % static_cast<int>(n);
      add(s, {base + i, base + j, top + j});
      add(s, {base + i, top + j, top + i});
    }
  }

  void box(int s, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
    const Eigen::Vector3d d = hi - lo;
    prism(s, {{0, 0}, {d.x(), 0}, {d.x(), d.y()}, {0, d.y()}}, lo, Eigen::Vector3d::UnitX(),
          Eigen::Vector3d::UnitY(), d.z());
  }

  // A side outline in the (x, y) plane extruded across z in [z0, z1].
  void side_prism(int s, const std::vector<Eigen::Vector2d>& xy, double z0, double z1) {
    prism(s, xy, {0, 0, z0}, Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(), z1 - z0);
  }

  // A regular `sides`-gon cylinder of circumradius `radius` from `start` along
  // `axis` for `length`. For horizontal axes a vertex points straight down, so a
  // wheel centred at y = r touches the ground (y = 0) exactly.
  void cylinder(int s, const Eigen::Vector3d& start, const Eigen::Vector3d& axis, double radius, double length,
                int sides) {
    const Eigen::Vector3d a = axis.normalized();
    // Any u perpendicular to the axis; v completes u x v = a.
    const Eigen::Vector3d helper = std::abs(a.y()) < 0.9 ? Eigen::Vector3d::UnitY() : Eigen::Vector3d::UnitX();
    const Eigen::Vector3d u = helper.cross(a).normalized();
    const Eigen::Vector3d v = a.cross(u);
    std::vector<Eigen::Vector2d> ring;
    for (int k = 0; k < sides; ++k) {
      const double t = 2.0 * M_PI * k / sides - M_PI / 2;
      ring.push_back(radius * Eigen::Vector2d(std::cos(t), std::sin(t)));
    }
    prism(s, ring, start, u, v, length);
  }

  Model build(std::string name) {
    Model m = build_brep(std::move(name), positions_, triangles_, triangle_surface_, surfaces_);
    recentre(m);
    return m;
  }

 private:
  void add(int s, std::array<int, 3> t) {
    triangles_.push_back(t);
    triangle_surface_.push_back(s);
  }
  std::vector<Eigen::Vector3d> positions_;
  std::vector<std::array<int, 3>> triangles_;
  std::vector<int> triangle_surface_;
  std::vector<Surface> surfaces_;
};

using V2 = Eigen::Vector2d;
using V3 = Eigen::Vector3d;

// M113-like APC: 4.86 m long, 2.69 m wide over the tracks, 2.5 m to the cupola top;
// hull 0.41 m above ground, sloped lower nose and long upper glacis; engine front
// right (under the engine_deck plate), exhaust on the right side near the front.
Model apc() {
  Builder b;
  const int hull = b.surface("hull", paint());
  const int deck = b.surface("engine_deck", engine());
  const int exh = b.surface("exhaust", exhaust());
  const int tracks = b.surface("tracks", running_gear());
  const int cupola = b.surface("cupola", paint());

  b.side_prism(hull, {V2(0.0, 0.41), V2(4.20, 0.41), V2(4.86, 1.00), V2(4.10, 1.85), V2(0.0, 1.85)}, -0.96, 0.96);
  b.box(deck, {3.0, 1.83, 0.10}, {3.95, 1.87, 0.90});
  b.cylinder(exh, {3.55, 1.62, 0.90}, V3::UnitZ(), 0.09, 0.20, 12);
  // Track loops: a hexagonal side outline around the road wheels, each 0.38 m wide.
  const std::vector<V2> track = {V2(0.45, 0.0), V2(4.10, 0.0), V2(4.62, 0.55), V2(4.45, 0.95),
                                 V2(0.15, 0.95), V2(0.05, 0.55)};
  b.side_prism(tracks, track, 0.965, 1.345);
  b.side_prism(tracks, track, -1.345, -0.965);
  b.cylinder(cupola, {1.9, 1.80, 0.45}, V3::UnitY(), 0.42, 0.70, 16);
  return b.build("apc");
}

// Tank with turret: hull 7.9 x 3.7 x 1.3 m (0.45 m ground clearance) on tracks,
// turret 3.5 x 2.5 x 0.9 m sunk 0.25 m into the hull roof (total height 2.4 m),
// a 4.9 m gun forward, engine deck and exhaust at the rear.
Model tank() {
  Builder b;
  const int hull = b.surface("hull", paint());
  const int turret = b.surface("turret", paint());
  const int gun = b.surface("gun", paint());
  const int deck = b.surface("engine_deck", engine());
  const int exh = b.surface("exhaust", exhaust());
  const int tracks = b.surface("tracks", running_gear());

  // Lower hull between the tracks; upper hull over them, with the glacis.
  b.box(hull, {0.3, 0.45, -1.15}, {7.4, 1.05, 1.15});
  b.side_prism(hull, {V2(0.0, 1.0), V2(7.1, 1.0), V2(7.9, 1.35), V2(7.3, 1.75), V2(0.0, 1.75)}, -1.85, 1.85);
  const std::vector<V2> track = {V2(0.45, 0.0), V2(7.35, 0.0), V2(7.85, 0.55), V2(7.65, 0.98),
                                 V2(0.15, 0.98), V2(0.02, 0.5)};
  b.side_prism(tracks, track, 1.2, 1.84);
  b.side_prism(tracks, track, -1.84, -1.2);
  // Turret outline seen from above in (z, x): u = z, v = x so u x v = +y (up).
  b.prism(turret,
          {V2(-1.25, 2.4), V2(1.25, 2.4), V2(1.25, 5.2), V2(0.55, 5.9), V2(-0.55, 5.9), V2(-1.25, 5.2)},
          {0, 1.5, 0}, V3::UnitZ(), V3::UnitX(), 0.9);
  b.cylinder(gun, {5.0, 2.0, 0.0}, V3::UnitX(), 0.08, 4.9, 12);
  b.box(deck, {0.25, 1.72, -1.3}, {2.2, 1.78, 1.3});
  b.box(exh, {-0.03, 1.15, -1.0}, {0.05, 1.6, 1.0});
  return b.build("tank");
}

// M35-like 2.5 t cargo truck: 6.7 x 2.4 x 2.9 m (to the canvas top of the bed);
// bonnet over the engine at the front, cab with glass windscreen, covered cargo bed,
// six 1.0 m wheels (front axle, rear tandem), vertical exhaust stack behind the cab.
Model truck() {
  Builder b;
  const int hull = b.surface("hull", paint());  // the chassis frame
  const int eng = b.surface("engine", engine());
  const int cab = b.surface("cab", paint());
  const int screen = b.surface("windscreen", glass());
  const int bed = b.surface("cargo_bed", paint());
  const int wheels = b.surface("wheels", running_gear());
  const int exh = b.surface("exhaust", exhaust());

  b.box(hull, {0.3, 0.55, -0.5}, {6.5, 0.85, 0.5});
  b.side_prism(eng, {V2(5.5, 0.85), V2(6.7, 0.85), V2(6.7, 1.65), V2(6.5, 1.85), V2(5.5, 1.9)}, -0.8, 0.8);
  b.box(cab, {4.3, 0.85, -1.1}, {5.5, 2.35, 1.1});
  b.box(screen, {5.48, 1.95, -1.0}, {5.54, 2.3, 1.0});
  b.box(bed, {0.0, 1.1, -1.18}, {4.2, 2.9, 1.18});
  for (double x : {1.2, 2.5, 5.6}) {
    b.cylinder(wheels, {x, 0.5, 0.9}, V3::UnitZ(), 0.5, 0.3, 14);
    b.cylinder(wheels, {x, 0.5, -1.2}, V3::UnitZ(), 0.5, 0.3, 14);
  }
  b.cylinder(exh, {4.25, 1.0, 1.0}, V3::UnitY(), 0.06, 1.5, 12);
  return b.build("truck");
}

}  // namespace

std::vector<std::string> builtin_model_names() { return {"apc", "tank", "truck"}; }

Model builtin_model(std::string_view name) {
  if (name == "apc") return apc();
  if (name == "tank") return tank();
  if (name == "truck") return truck();
  throw InputError("<builtin>", std::string(name), "unknown built-in model; known: apc, tank, truck");
}

}  // namespace mv
