#include "cad/primitives.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <numbers>
#include <random>
#include <string>

#include "geometry/error.h"

namespace mv::brlcad {
namespace {

using Eigen::AlignedBox3d;
using Eigen::Vector3d;
constexpr double kPi = 3.14159265358979323846;
const Vector3d o(0, 0, 0), x(1, 0, 0), y(0, 1, 0), z(0, 0, 1);

Solid solid(const std::string& name, Shape shape) {
  Solid s;
  s.name = name;
  s.shape = std::move(shape);
  s.line = 12;
  return s;
}

AlignedBox3d box(const Vector3d& lo, const Vector3d& hi) { return AlignedBox3d(lo, hi); }

AlignedBox3d bounds_of(const TriangleMesh& m) {
  AlignedBox3d b;
  for (const auto& p : m.positions) b.extend(p);
  return b;
}

// Every mesh: closed, outward, no zero-area triangles, no duplicated positions (welded).
void expect_well_formed(const TriangleMesh& m) {
  ASSERT_FALSE(m.triangles.empty());
  EXPECT_TRUE(is_closed_and_oriented(m));
  EXPECT_GT(mesh_volume(m), 0);
  const double diag = bounds_of(m).diagonal().norm();
  double min_area = INFINITY;
  for (const auto& t : m.triangles) {
    const Vector3d &a = m.positions[t[0]], &b = m.positions[t[1]], &c = m.positions[t[2]];
    min_area = std::min(min_area, (b - a).cross(c - a).norm() / 2);
  }
  EXPECT_GT(min_area, 1e-9 * diag * diag);
  // Positions rounded to 1e-7 of the size: a seam left unwelded shows up as a repeat.
  std::map<std::array<long long, 3>, int> seen;
  int repeats = 0;
  for (const auto& p : m.positions) {
    std::array<long long, 3> key;
    for (int k = 0; k < 3; ++k) key[k] = std::llround(p[k] / (1e-7 * diag));
    repeats += ++seen[key] > 1;
  }
  EXPECT_EQ(repeats, 0);
}

// Tessellates at the default tolerance and checks the volume (0.5%) and the axis-aligned
// box (0.5% of its size on each axis) against closed forms.
TriangleMesh expect_shape(const Solid& s, double volume, const AlignedBox3d& expected,
                          const AlignedBox3d& bounds = AlignedBox3d()) {
  SCOPED_TRACE(s.name);
  const TriangleMesh m = tessellate(s, TessellationTolerance(), bounds);
  expect_well_formed(m);
  EXPECT_NEAR(mesh_volume(m), volume, 0.005 * volume);
  const AlignedBox3d got = bounds_of(m);
  for (int k = 0; k < 3; ++k) {
    const double tol = 0.005 * expected.sizes()[k] + 1e-9;
    EXPECT_NEAR(got.min()[k], expected.min()[k], tol) << "axis " << k;
    EXPECT_NEAR(got.max()[k], expected.max()[k], tol) << "axis " << k;
  }
  return m;
}

// BRL-CAD's vertex order: 1-4 the bottom face, 5-8 above them.
Arb8 box_arb(const Vector3d& lo, const Vector3d& hi) {
  Arb8 a;
  a.vertices = {Vector3d(lo.x(), lo.y(), lo.z()), Vector3d(hi.x(), lo.y(), lo.z()), Vector3d(hi.x(), hi.y(), lo.z()),
                Vector3d(lo.x(), hi.y(), lo.z()), Vector3d(lo.x(), lo.y(), hi.z()), Vector3d(hi.x(), lo.y(), hi.z()),
                Vector3d(hi.x(), hi.y(), hi.z()), Vector3d(lo.x(), hi.y(), hi.z())};
  return a;
}

Tgc tgc(Vector3d v, Vector3d h, Vector3d a, Vector3d b, Vector3d c, Vector3d d) { return Tgc{v, h, a, b, c, d}; }

PipePoint pp(Vector3d p, double od, double id, double bend) { return PipePoint{p, od, id, bend}; }

// The same shape moved rigidly by x -> r x + t.
Shape moved(const Shape& shape, const Eigen::Matrix3d& r, const Vector3d& t) {
  if (auto* a = std::get_if<Arb8>(&shape)) {
    Arb8 out = *a;
    for (auto& v : out.vertices) v = r * v + t;
    return out;
  }
  if (auto* g = std::get_if<Tgc>(&shape)) return Tgc{r * g->v + t, r * g->h, r * g->a, r * g->b, r * g->c, r * g->d};
  if (auto* e = std::get_if<Ell>(&shape)) return Ell{r * e->v + t, r * e->a, r * e->b, r * e->c};
  if (auto* o = std::get_if<Tor>(&shape)) return Tor{r * o->v + t, r * o->h, o->r_a, o->r_h};
  if (auto* p = std::get_if<Pipe>(&shape)) {
    Pipe out = *p;
    for (auto& q : out.points) q.position = r * q.position + t;
    return out;
  }
  Arbn out = std::get<Arbn>(shape);
  for (auto& pl : out.planes) {
    const Vector3d n = r * pl.head<3>();
    pl << n, pl[3] + n.dot(t);
  }
  return out;
}

template <class F>
void expect_input_error(const std::string& name, F&& f) {
  try {
    f();
    ADD_FAILURE() << name << ": no InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), name) << e.what();
  }
}

using Kept = std::map<std::string, std::pair<Solid, double>>;  // name -> (solid, closed-form volume)

// ARBs (a box either handedness, the degenerate forms), the mesh check itself, ARBN and
// half-spaces, against closed forms.
void polyhedra(Kept& solids) {
  const auto keep = [&](const Solid& s, double volume) { solids.emplace(s.name, std::pair{s, volume}); };

  // --- ARBs: a box, the same with the other handedness, and the degenerate forms.
  {
    const Solid s = solid("box.s", box_arb(Vector3d(10, 20, 30), Vector3d(110, 70, 230)));
    expect_shape(s, 100.0 * 50 * 200, box(Vector3d(10, 20, 30), Vector3d(110, 70, 230)));
    keep(s, 1e6);
    Arb8 mirrored = std::get<Arb8>(s.shape);
    std::swap(mirrored.vertices[1], mirrored.vertices[3]);
    std::swap(mirrored.vertices[5], mirrored.vertices[7]);
    const TriangleMesh m =
        expect_shape(solid("box_mirrored.s", mirrored), 1e6, box(Vector3d(10, 20, 30), Vector3d(110, 70, 230)));
    EXPECT_EQ(m.positions.size(), 8u);
    EXPECT_EQ(m.triangles.size(), 12u);
  }
  {  // ARB6 wedge: the top face's ridge repeats 5 = 8 and 6 = 7
    Arb8 w;
    w.vertices = {Vector3d(0, 0, 0),   Vector3d(100, 0, 0),   Vector3d(100, 50, 0),  Vector3d(0, 50, 0),
                  Vector3d(0, 25, 80), Vector3d(100, 25, 80), Vector3d(100, 25, 80), Vector3d(0, 25, 80)};
    const TriangleMesh m =
        expect_shape(solid("wedge.s", w), 100.0 * 50 * 80 / 2, box(Vector3d(0, 0, 0), Vector3d(100, 50, 80)));
    EXPECT_EQ(m.positions.size(), 6u);
    EXPECT_EQ(m.triangles.size(), 8u);  // 2 triangles + 3 quads
    keep(solid("wedge.s", w), 200000);
  }
  {  // ARB4: 1 2 3 1 4 4 4 4
    Arb8 t;
    const Vector3d p1(0, 0, 0), p2(100, 0, 0), p3(0, 100, 0), p4(0, 0, 100);
    t.vertices = {p1, p2, p3, p1, p4, p4, p4, p4};
    const TriangleMesh m = expect_shape(solid("tet.s", t), 1e6 / 6, box(p1, Vector3d(100, 100, 100)));
    EXPECT_EQ(m.triangles.size(), 4u);
    keep(solid("tet.s", t), 1e6 / 6);
  }
  {  // ARB5: a square base and the apex repeated four times
    Arb8 p = box_arb(Vector3d(0, 0, 0), Vector3d(100, 100, 0));
    for (int i = 4; i < 8; ++i) p.vertices[i] = Vector3d(50, 50, 120);
    const TriangleMesh m =
        expect_shape(solid("pyramid.s", p), 100.0 * 100 * 120 / 3, box(Vector3d(0, 0, 0), Vector3d(100, 100, 120)));
    EXPECT_EQ(m.triangles.size(), 6u);
    keep(solid("pyramid.s", p), 400000);
  }

  {  // a twisted top face (one corner raised): its quad is split, the hull stays closed
    Arb8 t = box_arb(Vector3d(0, 0, 0), Vector3d(100, 100, 100));
    t.vertices[6].z() = 130;
    SCOPED_TRACE("twisted.s");
    const TriangleMesh m = tessellate(solid("twisted.s", t), TessellationTolerance(), AlignedBox3d());
    expect_well_formed(m);
    EXPECT_GT(mesh_volume(m), 1e6);
    EXPECT_LT(mesh_volume(m), 1e6 + 100.0 * 100 * 30 / 3 + 1);
  }

  // --- The check itself: a tetrahedron, then with a face missing or turned over.
  {
    TriangleMesh tet{{Vector3d(0, 0, 0), Vector3d(1, 0, 0), Vector3d(0, 1, 0), Vector3d(0, 0, 1)},
                     {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}}};
    EXPECT_TRUE(is_closed_and_oriented(tet));
    EXPECT_NEAR(mesh_volume(tet), 1.0 / 6, 1e-15);
    TriangleMesh open = tet;
    open.triangles.pop_back();
    EXPECT_FALSE(is_closed_and_oriented(open));
    TriangleMesh turned = tet;
    std::swap(turned.triangles[3][1], turned.triangles[3][2]);
    EXPECT_FALSE(is_closed_and_oriented(turned));
    EXPECT_FALSE(is_closed_and_oriented(TriangleMesh()));
  }

  // --- ARBN: a box as 6 planes, an octahedron (four planes at each vertex).
  {
    Arbn a{{Eigen::Vector4d(1, 0, 0, 60), Eigen::Vector4d(-1, 0, 0, 40), Eigen::Vector4d(0, 1, 0, 50),
            Eigen::Vector4d(0, -1, 0, 50), Eigen::Vector4d(0, 0, 1, 100), Eigen::Vector4d(0, 0, -1, 0)}};
    const TriangleMesh m =
        expect_shape(solid("arbn_cube.s", a), 1e6, box(Vector3d(-40, -50, 0), Vector3d(60, 50, 100)));
    EXPECT_EQ(m.positions.size(), 8u);
    keep(solid("arbn_cube.s", a), 1e6);
    Arbn oct;
    for (int k = 0; k < 8; ++k) {
      const Vector3d n((k & 1) ? -1 : 1, (k & 2) ? -1 : 1, (k & 4) ? -1 : 1);
      oct.planes.emplace_back(n.x() / std::sqrt(3), n.y() / std::sqrt(3), n.z() / std::sqrt(3), 100 / std::sqrt(3));
    }
    const TriangleMesh mo =
        expect_shape(solid("arbn_oct.s", oct), 4.0 / 3 * 1e6, box(Vector3d(-100, -100, -100), Vector3d(100, 100, 100)));
    EXPECT_EQ(mo.positions.size(), 6u);
    keep(solid("arbn_oct.s", oct), 4.0 / 3 * 1e6);
  }

  // --- Half-spaces cut to a box.
  {
    const AlignedBox3d bounds(Vector3d(0, 0, 0), Vector3d(100, 100, 100));
    const Solid slant = solid("half_slant.s", HalfSpace{Vector3d(1, 0, 1).normalized(), 100 / std::sqrt(2.0)});
    expect_shape(slant, 100.0 * 100 * 100 / 2, bounds, bounds);
    const Solid level = solid("half_level.s", HalfSpace{z, 30});
    const TriangleMesh m = expect_shape(level, 100.0 * 100 * 30, box(o, Vector3d(100, 100, 30)), bounds);
    EXPECT_EQ(m.positions.size(), 8u);
    const Solid all = solid("half_all.s", HalfSpace{-z, 1000});  // the whole box
    expect_shape(all, 1e6, bounds, bounds);
  }
}

// TGCs, ellipsoids, the torus and pipes, against closed forms.
void curved(Kept& solids) {
  const double pi = kPi;
  const auto keep = [&](const Solid& s, double volume) { solids.emplace(s.name, std::pair{s, volume}); };

  // --- TGCs.
  {
    const Solid s = solid("rcc.s", tgc(o, 1000 * z, 50 * x, 50 * y, 50 * x, 50 * y));
    expect_shape(s, pi * 50 * 50 * 1000, box(Vector3d(-50, -50, 0), Vector3d(50, 50, 1000)));
    keep(s, pi * 50 * 50 * 1000);
  }
  {
    const double v = pi * 200 / 3 * (80 * 80 + 80 * 30 + 30 * 30);
    const Solid s = solid("trc.s", tgc(o, 200 * z, 80 * x, 80 * y, 30 * x, 30 * y));
    expect_shape(s, v, box(Vector3d(-80, -80, 0), Vector3d(80, 80, 200)));
    keep(s, v);
    const Solid cone = solid("cone.s", tgc(o, 200 * z, 80 * x, 80 * y, 0 * x, 0 * y));
    expect_shape(cone, pi * 80 * 80 * 200 / 3, box(Vector3d(-80, -80, 0), Vector3d(80, 80, 200)));
    keep(cone, pi * 80 * 80 * 200 / 3);
  }
  {  // elliptical ends of different shapes, oblique h: area(s) = pi A(s) B(s), A, B linear in s
    const double a0 = 100, b0 = 50, c0 = 40, d0 = 60, height = 300;
    const double v = pi * height * (a0 * b0 + (a0 * (d0 - b0) + b0 * (c0 - a0)) / 2 + (c0 - a0) * (d0 - b0) / 3);
    const Vector3d h(30, -20, height);
    const AlignedBox3d expected(Vector3d(-100, -80, 0), Vector3d(100, 50, 300));
    const Solid s = solid("tgc.s", tgc(o, h, a0 * x, b0 * y, c0 * x, d0 * y));
    expect_shape(s, v, expected);
    keep(s, v);
    // a and b swapped: h on the other side of a x b, still outward.
    expect_shape(solid("tgc_flipped.s", tgc(o, h, b0 * y, a0 * x, d0 * y, c0 * x)), v, expected);
    // top flattened to a segment (d = 0): area(s) = pi a0 * b0 (1 - s)
    const Solid flat = solid("tgc_flat_top.s", tgc(o, 100 * z, 100 * x, 100 * y, 100 * x, 0 * y));
    expect_shape(flat, pi * 100 * 100 * 100 / 2, box(Vector3d(-100, -100, 0), Vector3d(100, 100, 100)));
    const Solid flat_c = solid("tgc_flat_top_c.s", tgc(o, 100 * z, 100 * x, 100 * y, 0 * x, 100 * y));
    expect_shape(flat_c, pi * 100 * 100 * 100 / 2, box(Vector3d(-100, -100, 0), Vector3d(100, 100, 100)));
  }

  // --- Ellipsoids.
  {
    const Solid s = solid("sph.s", Ell{Vector3d(5, 6, 7), 1000 * x, 1000 * y, 1000 * z});
    expect_shape(s, 4 * pi / 3 * 1e9, box(Vector3d(-995, -994, -993), Vector3d(1005, 1006, 1007)));
    keep(s, 4 * pi / 3 * 1e9);
    const Solid e = solid("ell.s", Ell{o, 300 * x, 200 * y, 100 * z});
    const double v = 4 * pi / 3 * 300 * 200 * 100;
    expect_shape(e, v, box(Vector3d(-300, -200, -100), Vector3d(300, 200, 100)));
    keep(e, v);
    expect_shape(solid("ell_left.s", Ell{o, 300 * x, 200 * y, -100 * z}), v,
                 box(Vector3d(-300, -200, -100), Vector3d(300, 200, 100)));
  }

  // --- Torus: V = 2 pi^2 R r^2.
  {
    const Solid s = solid("tor.s", Tor{o, z, 500, 100});
    const double v = 2 * pi * pi * 500 * 100 * 100;
    expect_shape(s, v, box(Vector3d(-600, -600, -100), Vector3d(600, 600, 100)));
    keep(s, v);
  }

  // --- Pipes: V = pi/4 (od^2 - id^2) * centre-line length, a bend's length its arc.
  {
    const double len = 800 + 800 + pi / 2 * 200;
    const AlignedBox3d expected(Vector3d(0, -50, -50), Vector3d(1050, 1000, 50));
    Pipe p{{pp(o, 100, 0, 200), pp(Vector3d(1000, 0, 0), 100, 0, 200), pp(Vector3d(1000, 1000, 0), 100, 0, 200)}};
    expect_shape(solid("pipe.s", p), pi / 4 * 100 * 100 * len, expected);
    keep(solid("pipe.s", p), pi / 4 * 100 * 100 * len);
    for (auto& q : p.points) q.inner_diameter = 60;
    const double hollow = pi / 4 * (100 * 100 - 60 * 60) * len;
    expect_shape(solid("pipe_hollow.s", p), hollow, expected);
    keep(solid("pipe_hollow.s", p), hollow);
  }
  {  // two bends in different planes: the frame is transported, the tube does not twist
    Pipe p{{pp(o, 100, 40, 200), pp(Vector3d(1000, 0, 0), 100, 40, 200), pp(Vector3d(1000, 1000, 0), 100, 40, 200),
            pp(Vector3d(1000, 1000, 1000), 100, 40, 200)}};
    const double v = pi / 4 * (100 * 100 - 40 * 40) * (800 + 600 + 800 + 2 * (pi / 2 * 200));
    expect_shape(solid("pipe_3d.s", p), v, box(Vector3d(0, -50, -50), Vector3d(1050, 1050, 1000)));
    keep(solid("pipe_3d.s", p), v);
  }
  {  // straight frustum (od 100 -> 60) and a collinear interior point (no bend)
    Pipe p{{pp(o, 100, 0, 0), pp(Vector3d(0, 0, 300), 60, 0, 0)}};
    expect_shape(solid("pipe_cone.s", p), pi * 300 / 3 * (50 * 50 + 50 * 30 + 30 * 30),
                 box(Vector3d(-50, -50, 0), Vector3d(50, 50, 300)));
    Pipe c{{pp(o, 100, 20, 150), pp(Vector3d(0, 500, 0), 100, 20, 150), pp(Vector3d(0, 1000, 0), 100, 20, 150)}};
    expect_shape(solid("pipe_straight.s", c), pi / 4 * (100 * 100 - 20 * 20) * 1000,
                 box(Vector3d(-50, 0, -50), Vector3d(50, 1000, 50)));
  }
}

// A random rigid motion leaves the volume (and the triangle count) as it was.
void rotated(const Kept& solids) {
  {
    std::mt19937 rng(20240611);
    std::normal_distribution<double> g(0, 1);
    for (const auto& [name, entry] : solids) {
      SCOPED_TRACE(name);
      const Eigen::Matrix3d r = Eigen::Quaterniond(g(rng), g(rng), g(rng), g(rng)).normalized().toRotationMatrix();
      const Vector3d t(300 * g(rng), 300 * g(rng), 300 * g(rng));
      const Solid s = solid(name, moved(entry.first.shape, r, t));
      const TriangleMesh m = tessellate(s, TessellationTolerance(), AlignedBox3d());
      const TriangleMesh m0 = tessellate(entry.first, TessellationTolerance(), AlignedBox3d());
      expect_well_formed(m);
      EXPECT_NEAR(mesh_volume(m), mesh_volume(m0), 1e-6 * entry.second);
      EXPECT_NEAR(mesh_volume(m), entry.second, 0.005 * entry.second);
      EXPECT_EQ(m.triangles.size(), m0.triangles.size());
    }
  }
}

void tolerances() {
  {
    const Solid sph = solid("sph.s", Ell{o, 1000 * x, 1000 * y, 1000 * z});
    const Solid small = solid("small.s", Ell{o, 10 * x, 10 * y, 10 * z});
    const auto count = [&](const Solid& s, const TessellationTolerance& t) {
      return tessellate(s, t, AlignedBox3d()).triangles.size();
    };
    TessellationTolerance tight;
    tight.relative = 2e-5;
    EXPECT_GT(count(sph, tight), count(sph, TessellationTolerance()));
    // Relative to the solid (the default) or to the curve: the count does not depend on
    // the size.
    EXPECT_EQ(count(sph, TessellationTolerance()), count(small, TessellationTolerance()));
    EXPECT_EQ(count(sph, tight), count(small, tight));
    // Alone, a solid is its own object: the default is 5e-5 of its diameter.
    EXPECT_EQ(count(sph, TessellationTolerance()), count(sph, TessellationTolerance().resolved(2000)));
    const auto sagitta = [](double r, int n) { return r * (1 - std::cos(kPi / n)); };

    // Absolute only: the fewest segments whose sagitta is <= absolute_mm; grows with r.
    TessellationTolerance abs;
    abs.object_relative = 0;
    abs.absolute_mm = 1;
    const int n_abs = abs.segments_for_radius(1000);
    EXPECT_LE(sagitta(1000, n_abs), 1.0);
    EXPECT_GT(sagitta(1000, n_abs - 1), 1.0);
    EXPECT_EQ(abs.segments_for_radius(10), abs.min_segments);  // clamped up
    EXPECT_GT(count(sph, abs), count(small, abs));
    abs.absolute_mm = 0.1;
    EXPECT_GT(abs.segments_for_radius(1000), n_abs);

    // Normal only: adjacent facets within normal_deg.
    TessellationTolerance normal;
    normal.object_relative = 0;
    normal.normal_deg = 10;
    const int n_norm = normal.segments_for_radius(1000);
    EXPECT_EQ(n_norm, 36);
    EXPECT_EQ(normal.segments_for_radius(1), 36);
    normal.normal_deg = 7;
    EXPECT_LE(2 * kPi / normal.segments_for_radius(5), 7 * kPi / 180);
    EXPECT_GT(2 * kPi / (normal.segments_for_radius(5) - 1), 7 * kPi / 180);

    // Several set: each bounds the count, so it is the largest of their counts.
    TessellationTolerance both;
    both.object_relative = 0;
    both.absolute_mm = 1;
    both.normal_deg = 10;
    EXPECT_EQ(both.segments_for_radius(1000), std::max(n_abs, n_norm));
    EXPECT_EQ(both.segments_for_radius(20), 36);
    // Object-relative, resolved: 5e-5 of a 20 m object is an absolute 1 mm, unless an
    // absolute tolerance is tighter; unresolvable on an empty object.
    const TessellationTolerance twenty_metres = TessellationTolerance().resolved(20000);
    EXPECT_DOUBLE_EQ(twenty_metres.absolute_mm, 1.0);
    EXPECT_EQ(twenty_metres.object_relative, 0.0);
    EXPECT_EQ(twenty_metres.segments_for_radius(1000), n_abs);
    TessellationTolerance with_abs;
    with_abs.absolute_mm = 0.5;
    EXPECT_EQ(with_abs.resolved(20000).absolute_mm, 0.5);
    with_abs.absolute_mm = 5;
    EXPECT_DOUBLE_EQ(with_abs.resolved(20000).absolute_mm, 1.0);
    EXPECT_EQ(TessellationTolerance().resolved(0).object_relative, 5e-5);
    // max_segments clamps.
    TessellationTolerance fine;
    fine.relative = 1e-12;
    EXPECT_EQ(fine.segments_for_radius(1000), fine.max_segments);
    fine.max_segments = 50;
    EXPECT_EQ(fine.segments_for_radius(1000), 50);

    // The torus: its major circle from r_a + r_h, its tube from r_h.
    const Solid tor = solid("tor.s", Tor{o, z, 500, 100});
    abs.absolute_mm = 0.5;
    EXPECT_EQ(count(tor, abs), 2u * abs.segments_for_radius(600) * abs.segments_for_radius(100));
  }
}

// validate() and degenerate primitives.
void rejections() {
  // --- validate() rejects bad values with the key that is wrong.
  {
    const auto rejects = [](TessellationTolerance t, const std::string& key) {
      try {
        t.validate();
        ADD_FAILURE() << key << ": accepted";
      } catch (const InputError& e) {
        EXPECT_EQ(e.key(), key) << e.what();
      }
    };
    EXPECT_NO_THROW(TessellationTolerance().validate());
    TessellationTolerance t;
    t.absolute_mm = -1;
    rejects(t, "tolerance.absolute_mm");
    t = {};
    t.relative = NAN;
    rejects(t, "tolerance.relative");
    t = {};
    t.normal_deg = INFINITY;
    rejects(t, "tolerance.normal_deg");
    t = {};
    t.object_relative = 0;
    rejects(t, "tolerance.object_relative");  // none set
    t = {};
    t.object_relative = -1;
    rejects(t, "tolerance.object_relative");
    t = {};
    t.min_segments = 2;
    rejects(t, "tolerance.min_segments");
    t = {};
    t.max_segments = 5;
    rejects(t, "tolerance.max_segments");
    EXPECT_THROW(tessellate(solid("s", Tor{o, z, 5, 1}), t, AlignedBox3d()), InputError);
  }

  // --- Degenerate primitives throw InputError naming the solid.
  {
    const TessellationTolerance t;
    const AlignedBox3d none;
    const auto throws = [&](const Solid& s) { expect_input_error(s.name, [&] { tessellate(s, t, none); }); };
    throws(solid("no_h.s", tgc(o, 0 * z, 50 * x, 50 * y, 50 * x, 50 * y)));
    throws(solid("flat_h.s", tgc(o, 100 * x, 50 * x, 50 * y, 50 * x, 50 * y)));
    throws(solid("parallel_cd.s", tgc(o, 100 * z, 100 * x, 100 * y, 100 * x, 50 * x)));
    throws(solid("no_ab.s", tgc(o, 100 * z, 0 * x, 0 * y, 0 * x, 0 * y)));
    throws(solid("flat_arb.s", box_arb(Vector3d(0, 0, 0), Vector3d(100, 100, 0))));
    Arb8 point;
    point.vertices.fill(Vector3d(1, 2, 3));
    throws(solid("point_arb.s", point));
    throws(solid("one_point.p", Pipe{{pp(o, 10, 0, 20)}}));
    throws(solid("repeated_point.p", Pipe{{pp(o, 10, 0, 20), pp(o, 10, 0, 20)}}));
    throws(solid("id_ge_od.p", Pipe{{pp(o, 10, 10, 20), pp(100 * z, 10, 10, 20)}}));
    throws(
        solid("tight_bend.p", Pipe{{pp(o, 10, 0, 20), pp(100 * x, 10, 0, 2), pp(Vector3d(100, 100, 0), 10, 0, 20)}}));
    throws(
        solid("big_bend.p", Pipe{{pp(o, 10, 0, 20), pp(100 * x, 10, 0, 500), pp(Vector3d(100, 100, 0), 10, 0, 20)}}));
    throws(solid("zero_axis.e", Ell{o, 10 * x, 0 * y, 10 * z}));
    throws(solid("thin.t", Tor{o, z, 10, 0}));
    throws(solid("fat.t", Tor{o, z, 10, 12}));
    // A horn torus (r_h = r_a, as asc2g clamps it and the M35's old.s79 is) is a
    // solid: closed, with the volume 2 pi^2 r_a r_h^2.
    const TriangleMesh horn = tessellate(solid("horn.t", Tor{o, z, 10, 10}), t, none);
    EXPECT_TRUE(is_closed_and_oriented(horn));
    EXPECT_NEAR(mesh_volume(horn), 2 * std::numbers::pi * std::numbers::pi * 10 * 100,
                0.005 * 2 * std::numbers::pi * std::numbers::pi * 10 * 100);
    throws(solid("open.n", Arbn{{Eigen::Vector4d(1, 0, 0, 1), Eigen::Vector4d(-1, 0, 0, 1), Eigen::Vector4d(0, 1, 0, 1),
                                 Eigen::Vector4d(0, -1, 0, 1), Eigen::Vector4d(0, 0, 1, 1)}}));
    expect_input_error("away.h", [&] {
      tessellate(solid("away.h", HalfSpace{z, -10}), t, AlignedBox3d(Vector3d(0, 0, 0), Vector3d(1, 1, 1)));
    });
    expect_input_error("unbounded.h", [&] { tessellate(solid("unbounded.h", HalfSpace{z, 1}), t, none); });
    try {
      tessellate(solid("no_h.s", tgc(o, 0 * z, 50 * x, 50 * y, 50 * x, 50 * y)), t, none);
    } catch (const InputError& e) {
      EXPECT_EQ(e.key(), "line 12");
      EXPECT_NE(e.problem().find("tgc"), std::string::npos) << e.problem();
    }
  }
}

TEST(Tessellation, Behaviour) {
  Kept solids;
  polyhedra(solids);
  curved(solids);
  rotated(solids);
  tolerances();
  rejections();
}

}  // namespace
}  // namespace mv::brlcad
