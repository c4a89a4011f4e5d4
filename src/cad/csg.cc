#include "cad/csg.h"

#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/assertions_behaviour.h>
#include <CGAL/Polygon_mesh_processing/corefinement.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Surface_mesh.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <limits>
#include <map>
#include <optional>
#include <stdexcept>
#include <thread>
#include <utility>

#include "cad/csg_expr.h"
#include "cad/csg_workers.h"
#include "geometry/error.h"

namespace mv::brlcad {
namespace {

using detail::Expr;
using detail::LeafInstance;
using detail::RegionProgram;

namespace PMP = CGAL::Polygon_mesh_processing;
using Kernel = CGAL::Exact_predicates_exact_constructions_kernel;
using ExactMesh = CGAL::Surface_mesh<Kernel::Point_3>;

// ---------------------------------------------------------------------------------
// Evaluation.

bool disjoint(const Eigen::AlignedBox3d& a, const Eigen::AlignedBox3d& b) {
  // A margin far below any modelled feature: a touching pair still goes through
  // corefinement, which resolves shared faces exactly.
  const double eps = 1e-6;
  for (int i = 0; i < 3; ++i)
    if (a.max()[i] + eps < b.min()[i] || b.max()[i] + eps < a.min()[i]) return true;
  return false;
}

struct Operand {
  ExactMesh mesh;
  Eigen::AlignedBox3d box;  // of the mesh's vertices (mm); empty for an empty operand
  // False when the mesh intersects itself (a solid whose description folds over
  // itself), which corefinement must not be given: its booleans keep the operands.
  bool valid = true;
  bool empty() const { return box.isEmpty(); }
};

// The mesh placed by a 4x4 affine map (a mirroring one re-wound so it stays outward).
Operand to_operand(const TriangleMesh& local, const Eigen::Matrix4d& object_from_local) {
  Operand out;
  const Eigen::Matrix3d linear = object_from_local.topLeftCorner<3, 3>();
  const Eigen::Vector3d shift = object_from_local.topRightCorner<3, 1>();
  const bool mirrored = linear.determinant() < 0;
  std::vector<ExactMesh::Vertex_index> ids;
  ids.reserve(local.positions.size());
  for (const Eigen::Vector3d& p : local.positions) {
    const Eigen::Vector3d q = linear * p + shift;
    out.box.extend(q);
    ids.push_back(out.mesh.add_vertex(Kernel::Point_3(q.x(), q.y(), q.z())));
  }
  for (const auto& t : local.triangles) {
    const auto a = ids[t[0]], b = ids[mirrored ? t[2] : t[1]], c = ids[mirrored ? t[1] : t[2]];
    out.mesh.add_face(a, b, c);
  }
  return out;
}

Eigen::AlignedBox3d box_of(const ExactMesh& mesh) {
  Eigen::AlignedBox3d box;
  for (const auto v : mesh.vertices()) {
    const auto& p = mesh.point(v);
    box.extend(Eigen::Vector3d(CGAL::to_double(p.x()), CGAL::to_double(p.y()), CGAL::to_double(p.z())));
  }
  return box;
}

void append(ExactMesh& to, const ExactMesh& from) {
  std::vector<ExactMesh::Vertex_index> map(from.vertices().size() + from.number_of_removed_vertices());
  for (const auto v : from.vertices()) map[v.idx()] = to.add_vertex(from.point(v));
  for (const auto f : from.faces()) {
    std::vector<ExactMesh::Vertex_index> corners;
    for (const auto v : CGAL::vertices_around_face(from.halfedge(f), from)) corners.push_back(map[v.idx()]);
    to.add_face(corners);
  }
}

// Adds `from` to `to` as further components (the caller knows they do not overlap, or
// is falling back): the mesh concatenated, the bounds grown, and the result usable by
// corefinement only when both were.
void absorb(Operand& to, const Operand& from) {
  append(to.mesh, from.mesh);
  to.box.extend(from.box);
  to.valid = to.valid && from.valid;
}

struct BooleanCounts {
  int run = 0, skipped = 0, failed = 0, self_intersecting = 0;
  bool corefine = true;  // false: every boolean that needs the kernel counts as failed
};

// a op b, deciding the cases disjoint bounds settle without corefinement.
Operand apply(BoolOp op, Operand a, Operand b, BooleanCounts& counts) {
  const bool apart = a.empty() || b.empty() || disjoint(a.box, b.box);
  if (apart) {
    ++counts.skipped;
    switch (op) {
      case BoolOp::union_op:
        if (a.empty()) return b;
        if (!b.empty()) absorb(a, b);
        return a;
      case BoolOp::subtract: return a;
      case BoolOp::intersect: return Operand{};
    }
  }
  if (!a.valid || !b.valid || !counts.corefine) {
    ++counts.failed;
    if (op == BoolOp::union_op) absorb(a, b);
    a.valid = false;
    return a;
  }
  ++counts.run;
  // Corefinement refines its operands in place, and a failure (a CGAL assertion,
  // thrown) can leave them half-refined: keep copies to fall back on.
  const Operand a_kept = a, b_kept = b;
  Operand out;
  bool ok = false;
  try {
    switch (op) {
      case BoolOp::union_op: ok = PMP::corefine_and_compute_union(a.mesh, b.mesh, out.mesh); break;
      case BoolOp::subtract: ok = PMP::corefine_and_compute_difference(a.mesh, b.mesh, out.mesh); break;
      case BoolOp::intersect: ok = PMP::corefine_and_compute_intersection(a.mesh, b.mesh, out.mesh); break;
    }
  } catch (const std::exception&) {
    ok = false;  // CGAL refuses some inputs (e.g. a non-manifold result): keep the left operand
  }
  if (!ok) {
    ++counts.failed;
    Operand kept = a_kept;
    if (op == BoolOp::union_op) absorb(kept, b_kept);
    return kept;
  }
  out.box = box_of(out.mesh);
  return out;
}

TriangleMesh to_triangle_mesh(const ExactMesh& mesh) {
  TriangleMesh out;
  std::vector<int> index(mesh.vertices().size() + mesh.number_of_removed_vertices(), -1);
  for (const auto v : mesh.vertices()) {
    const auto& p = mesh.point(v);
    index[v.idx()] = static_cast<int>(out.positions.size());
    out.positions.emplace_back(CGAL::to_double(p.x()), CGAL::to_double(p.y()), CGAL::to_double(p.z()));
  }
  for (const auto f : mesh.faces()) {
    std::vector<int> corners;
    for (const auto v : CGAL::vertices_around_face(mesh.halfedge(f), mesh)) {
      corners.push_back(index[v.idx()]);
      if (corners.size() > mesh.number_of_halfedges()) break;  // a broken face: left out (the region reads open)
    }
    if (corners.size() > mesh.number_of_halfedges()) continue;
    for (std::size_t k = 1; k + 1 < corners.size(); ++k) out.triangles.push_back({corners[0], corners[k], corners[k + 1]});
  }
  return out;
}

struct Tessellated {
  std::vector<TriangleMesh> local;  // per leaf, in the solid's frame
  std::size_t triangles = 0;
};

// Tessellates every leaf; half-spaces are cut to the finite leaves' bounds, padded.
Tessellated tessellate_leaves(const RegionProgram& p, const CsgOptions& options) {
  Tessellated out;
  out.local.resize(p.leaves.size());
  // Only the leaves the root reaches (a rewrite such as hollow_coaxial_tubes leaves
  // some behind).
  std::vector<bool> reached(p.leaves.size(), false), seen(p.nodes.size(), false);
  for (std::vector<std::size_t> stack{p.root}; !stack.empty();) {
    const std::size_t n = stack.back();
    stack.pop_back();
    if (seen[n]) continue;
    seen[n] = true;
    if (p.nodes[n].kind == Expr::Kind::leaf) reached[p.nodes[n].leaf] = true;
    for (const std::size_t c : p.nodes[n].children) stack.push_back(c);
  }
  Eigen::AlignedBox3d finite;
  auto is_half = [](const LeafInstance& l) { return l.solid && std::holds_alternative<HalfSpace>(l.solid->shape); };
  for (std::size_t i = 0; i < p.leaves.size(); ++i) {
    const LeafInstance& l = p.leaves[i];
    if (!l.solid || is_half(l) || !reached[i]) continue;
    out.local[i] = l.bore ? tessellate_bored(*l.solid, (*l.bore)[0], (*l.bore)[1], options.tolerance)
                          : tessellate(*l.solid, options.tolerance, Eigen::AlignedBox3d());
    for (const Eigen::Vector3d& q : out.local[i].positions)
      finite.extend((l.object_from_solid * q.homogeneous()).head<3>());
    out.triangles += out.local[i].triangles.size();
  }
  if (finite.isEmpty()) finite = Eigen::AlignedBox3d(Eigen::Vector3d::Constant(-1), Eigen::Vector3d::Constant(1));
  const Eigen::Vector3d pad = 0.1 * finite.sizes() + Eigen::Vector3d::Constant(1.0);
  const Eigen::AlignedBox3d padded(finite.min() - pad, finite.max() + pad);
  for (std::size_t i = 0; i < p.leaves.size(); ++i) {
    const LeafInstance& l = p.leaves[i];
    if (!is_half(l) || !reached[i]) continue;
    // The padded box in the half-space's own frame: the box around its 8 corners.
    const Eigen::Matrix4d solid_from_object = l.object_from_solid.inverse();
    Eigen::AlignedBox3d local;
    for (int c = 0; c < 8; ++c) {
      const Eigen::Vector3d corner = padded.corner(static_cast<Eigen::AlignedBox3d::CornerType>(c));
      local.extend((solid_from_object * corner.homogeneous()).head<3>());
    }
    out.local[i] = tessellate(*l.solid, options.tolerance, local);
    out.triangles += out.local[i].triangles.size();
  }
  return out;
}

// All operands united: spatially sorted along the axis they spread most, then merged
// pairwise in rounds (balanced), so each corefinement joins two pieces of similar size
// and apart pieces are only concatenated.
Operand unite_all(std::vector<Operand> parts, BooleanCounts& counts) {
  parts.erase(std::remove_if(parts.begin(), parts.end(), [](const Operand& o) { return o.empty(); }), parts.end());
  if (parts.empty()) return Operand{};
  Eigen::AlignedBox3d all;
  for (const Operand& o : parts) all.extend(o.box);
  int axis = 0;
  all.sizes().maxCoeff(&axis);
  std::sort(parts.begin(), parts.end(),
            [axis](const Operand& a, const Operand& b) { return a.box.center()[axis] < b.box.center()[axis]; });
  while (parts.size() > 1) {
    std::vector<Operand> next;
    next.reserve((parts.size() + 1) / 2);
    for (std::size_t i = 0; i + 1 < parts.size(); i += 2)
      next.push_back(apply(BoolOp::union_op, std::move(parts[i]), std::move(parts[i + 1]), counts));
    if (parts.size() % 2) next.push_back(std::move(parts.back()));
    parts = std::move(next);
  }
  return std::move(parts.front());
}

// base - (cutters that reach it, united).
Operand subtract_all(Operand base, std::vector<Operand> cutters, BooleanCounts& counts) {
  if (base.empty()) return base;
  std::vector<Operand> reaching;
  for (Operand& c : cutters) {
    if (c.empty() || disjoint(base.box, c.box))
      ++counts.skipped;
    else
      reaching.push_back(std::move(c));
  }
  if (reaching.empty()) return base;
  return apply(BoolOp::subtract, std::move(base), unite_all(std::move(reaching), counts), counts);
}

Operand intersect_all(std::vector<Operand> parts, BooleanCounts& counts) {
  if (parts.empty()) return Operand{};
  Operand out = std::move(parts.front());
  for (std::size_t i = 1; i < parts.size(); ++i) out = apply(BoolOp::intersect, std::move(out), std::move(parts[i]), counts);
  return out;
}

// Evaluates the region's DAG bottom-up with an explicit stack. A node used by several
// parents (a memoised combination) is evaluated once and copied for all but its last use.
Operand evaluate_dag(const RegionProgram& p, const Tessellated& leaves, BooleanCounts& counts) {
  const std::size_t n = p.nodes.size();
  std::vector<int> uses(n, 0);
  for (const Expr& e : p.nodes)
    for (const std::size_t c : e.children) ++uses[c];
  ++uses[p.root];
  std::vector<std::optional<Operand>> value(n);
  enum class State : unsigned char { unseen, open, done };
  std::vector<State> state(n, State::unseen);
  auto take = [&](std::size_t c) {
    if (--uses[c] == 0) {
      Operand o = std::move(*value[c]);
      value[c].reset();
      return o;
    }
    return *value[c];
  };
  std::vector<std::size_t> stack{p.root};
  while (!stack.empty()) {
    const std::size_t i = stack.back();
    const Expr& e = p.nodes[i];
    if (state[i] == State::done) {
      stack.pop_back();
      continue;
    }
    if (state[i] == State::unseen) {
      state[i] = State::open;
      for (const std::size_t c : e.children) {
        if (state[c] == State::open)  // the parser rejects cycles; a defence all the same
          throw InputError(p.name, "its tree refers to itself");
        if (state[c] == State::unseen) stack.push_back(c);
      }
      continue;
    }
    stack.pop_back();
    state[i] = State::done;
    std::vector<Operand> args;
    args.reserve(e.children.size());
    for (const std::size_t c : e.children) args.push_back(take(c));
    switch (e.kind) {
      case Expr::Kind::leaf: {
        const LeafInstance& l = p.leaves[e.leaf];
        value[i] = l.solid ? to_operand(leaves.local[e.leaf], l.object_from_solid) : Operand{};
      if (l.solid && counts.corefine) {  // (the check is the kernel's too)
        value[i]->valid = !PMP::does_self_intersect(value[i]->mesh);
        counts.self_intersecting += !value[i]->valid;
      }
        break;
      }
      case Expr::Kind::union_all: value[i] = unite_all(std::move(args), counts); break;
      case Expr::Kind::difference: {
        Operand base = std::move(args.front());
        args.erase(args.begin());
        value[i] = subtract_all(std::move(base), std::move(args), counts);
        break;
      }
      case Expr::Kind::intersection: value[i] = intersect_all(std::move(args), counts); break;
    }
  }
  return take(p.root);
}

// `total_triangles` is shared by the regions evaluated in parallel: the limit is on
// the whole object.
RegionMesh evaluate_region(const RegionProgram& p, const CsgOptions& options, const std::string& path,
                           std::atomic<std::size_t>& total_triangles, bool corefine) {
  RegionProgram program = p;
  detail::hollow_coaxial_tubes(program);
  Tessellated leaves;
  try {
    leaves = tessellate_leaves(program, options);
  } catch (const InputError& e) {
    throw InputError(path, "region '" + p.name + "': solid '" + e.file() + "': " + e.problem());
  }
  if (total_triangles.fetch_add(leaves.triangles) + leaves.triangles > options.max_triangles)
    throw InputError(path, "the object tessellates to more than " + std::to_string(options.max_triangles) +
                               " triangles (at region '" + p.name + "'); loosen the tessellation tolerance");
  BooleanCounts counts;
  counts.corefine = corefine;
  Operand result = evaluate_dag(program, leaves, counts);
  RegionMesh out;
  out.name = p.name;
  out.path = p.path;
  out.region = p.region;
  if (!result.empty()) out.mesh = to_triangle_mesh(result.mesh);
  out.triangles_tessellated = leaves.triangles;
  out.booleans = counts.run;
  out.booleans_skipped = counts.skipped;
  out.booleans_failed = counts.failed;
  out.closed = out.mesh.triangles.empty() || is_closed_and_oriented(out.mesh);
  return out;
}

// Every solid's parameters checked before any boolean (by tessellating it once), so a
// degenerate solid is reported at once, not after the booleans of the regions before
// it. Half-spaces are checked with their region's bounds, in evaluate_region.
// The triangles of every instance are counted too, so an object past max_triangles is
// refused before any boolean runs.
void validate_solids(const std::vector<RegionProgram>& programs, const CsgOptions& options, const std::string& path) {
  std::map<const Solid*, std::size_t> triangles;  // per solid tessellated
  std::size_t total = 0;
  for (const RegionProgram& p : programs)
    for (const LeafInstance& l : p.leaves) {
      if (!l.solid || std::holds_alternative<HalfSpace>(l.solid->shape)) continue;
      auto it = triangles.find(l.solid);
      if (it == triangles.end()) {
        try {
          it = triangles.emplace(l.solid, tessellate(*l.solid, options.tolerance, Eigen::AlignedBox3d()).triangles.size())
                   .first;
        } catch (const InputError& e) {
          throw InputError(path, "region '" + p.name + "': solid '" + e.file() + "': " + e.problem());
        }
      }
      total += it->second;
      if (total > options.max_triangles)
        throw InputError(path, "the object tessellates to more than " + std::to_string(options.max_triangles) +
                                   " triangles (at region '" + p.name + "'); loosen the tessellation tolerance");
    }
}

// The region programs of every object, each region instance once: two programs with
// the same region and the same leaves at the same placements are the same solid.
std::vector<RegionProgram> distinct_programs(const Database& db, const std::vector<std::string>& objects,
                                             const CsgOptions& options, const std::string& path,
                                             std::size_t& duplicates) {
  std::vector<RegionProgram> out;
  std::map<std::pair<const Combination*, const Solid*>, std::vector<std::size_t>> seen;  // -> indices in out
  const auto same = [](const RegionProgram& a, const RegionProgram& b) {
    if (a.leaves.size() != b.leaves.size() || a.root != b.root || a.nodes.size() != b.nodes.size()) return false;
    for (std::size_t i = 0; i < a.leaves.size(); ++i)
      if (a.leaves[i].solid != b.leaves[i].solid || a.leaves[i].object_from_solid != b.leaves[i].object_from_solid ||
          a.leaves[i].bore != b.leaves[i].bore)
        return false;
    for (std::size_t i = 0; i < a.nodes.size(); ++i)
      if (a.nodes[i].kind != b.nodes[i].kind || a.nodes[i].leaf != b.nodes[i].leaf ||
          a.nodes[i].children != b.nodes[i].children)
        return false;
    return true;
  };
  duplicates = 0;
  std::size_t leaves = 0;
  for (const std::string& object : objects) {
    for (RegionProgram& p : detail::region_programs(db, object, options, path)) {
      auto& candidates = seen[{p.region, p.leaves.empty() ? nullptr : p.leaves.front().solid}];
      if (std::any_of(candidates.begin(), candidates.end(), [&](std::size_t i) { return same(out[i], p); })) {
        ++duplicates;
        continue;
      }
      leaves += p.leaves.size();
      if (leaves > options.max_leaf_instances)
        throw InputError(path, "the objects expand to more than " + std::to_string(options.max_leaf_instances) +
                                   " solid instances");
      candidates.push_back(out.size());
      out.push_back(std::move(p));
    }
  }
  return out;
}

// The finite solids' bounds over every region (mm, object frame), from a coarse
// tessellation of each distinct solid: the scale object_relative is taken against.
Eigen::AlignedBox3d object_bounds(const std::vector<RegionProgram>& programs) {
  const TessellationTolerance coarse = TessellationTolerance::coarsest();
  std::map<const Solid*, Eigen::AlignedBox3d> local;
  Eigen::AlignedBox3d box;
  for (const RegionProgram& p : programs)
    for (const detail::LeafInstance& l : p.leaves) {
      if (!l.solid || std::holds_alternative<HalfSpace>(l.solid->shape)) continue;
      auto it = local.find(l.solid);
      if (it == local.end()) {
        Eigen::AlignedBox3d b;
        for (const Eigen::Vector3d& q : tessellate(*l.solid, coarse, Eigen::AlignedBox3d()).positions) b.extend(q);
        it = local.emplace(l.solid, b).first;
      }
      if (it->second.isEmpty()) continue;
      for (int corner = 0; corner < 8; ++corner) {
        const Eigen::Vector3d c = it->second.corner(static_cast<Eigen::AlignedBox3d::CornerType>(corner));
        box.extend((l.object_from_solid * c.homogeneous()).hnormalized());
      }
    }
  return box;
}

}  // namespace

CsgReport& CsgReport::operator+=(const CsgReport& o) {
  regions += o.regions;
  empty_regions += o.empty_regions;
  solids_tessellated += o.solids_tessellated;
  triangles_tessellated += o.triangles_tessellated;
  booleans += o.booleans;
  booleans_skipped += o.booleans_skipped;
  booleans_failed += o.booleans_failed;
  triangles += o.triangles;
  open_regions += o.open_regions;
  abandoned_regions += o.abandoned_regions;
  duplicate_regions += o.duplicate_regions;
  abandoned.insert(abandoned.end(), o.abandoned.begin(), o.abandoned.end());
  return *this;
}

void CsgOptions::validate() const {
  tolerance.validate();
  if (max_leaf_instances == 0) throw InputError("<options>", "csg.max_leaf_instances", "must be > 0");
  if (max_depth == 0) throw InputError("<options>", "csg.max_depth", "must be > 0");
  if (max_triangles == 0) throw InputError("<options>", "csg.max_triangles", "must be > 0");
  if (!(std::isfinite(region_seconds) && region_seconds > 0))
    throw InputError("<options>", "csg.region_seconds", "must be a finite time > 0 (s)");
  if (worker_memory_mb > (std::size_t(1) << 30)) throw InputError("<options>", "csg.worker_memory_mb", "must be <= 2^30 (MB)");
  if (threads < 0) throw InputError("<options>", "csg.threads", "must be >= 0 (0: all cores)");
}

std::vector<RegionMesh> evaluate_objects(const Database& db, const std::vector<std::string>& objects,
                                         const CsgOptions& given, const std::string& path, CsgReport* report) {
  given.validate();
  // CGAL's warnings (on with CGAL_DEBUG, for its assertions) go to stderr from inside
  // corefinement, e.g. "check violation: is_triangle_mesh" on an operand it then
  // handles: the report says what failed, so they are not printed.
  static const bool quiet = [] {
    CGAL::set_warning_handler([](const char*, const char*, const char*, int, const char*) {});
    return true;
  }();
  (void)quiet;
  std::size_t duplicates = 0;
  const std::vector<RegionProgram> programs = distinct_programs(db, objects, given, path, duplicates);
  CsgOptions options = given;
  options.tolerance = given.tolerance.resolved(object_bounds(programs).diagonal().norm());
  validate_solids(programs, options, path);
  std::vector<RegionMesh> out(programs.size());
  std::atomic<std::size_t> total_triangles{0};
  if (options.isolate) {
    detail::WorkerLimits limits;
    limits.workers = options.threads > 0 ? options.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    limits.seconds_per_region = options.region_seconds;
#ifndef __SANITIZE_ADDRESS__  // ASan reserves terabytes of address space for its shadow
    limits.memory_bytes = options.worker_memory_mb << 20;
#endif
    // In a worker, total_triangles counts that worker's regions; the whole object's
    // total is checked below.
    out = detail::evaluate_in_workers(
        programs.size(),
        [&](std::size_t i) { return evaluate_region(programs[i], options, path, total_triangles, true); },
        [&](std::size_t i, const std::string& why) {
          RegionMesh r = evaluate_region(programs[i], options, path, total_triangles, false);
          r.failure = why;
          return r;
        },
        limits);
    std::size_t all = 0;
    for (const RegionMesh& r : out) all += r.triangles_tessellated;
    if (all > options.max_triangles)
      throw InputError(path, "the object tessellates to more than " + std::to_string(options.max_triangles) +
                                 " triangles; loosen the tessellation tolerance");
  } else {
    std::optional<tbb::global_control> limit;
    if (options.threads > 0) limit.emplace(tbb::global_control::max_allowed_parallelism, options.threads);
    tbb::parallel_for(std::size_t{0}, programs.size(), [&](std::size_t i) {
      out[i] = evaluate_region(programs[i], options, path, total_triangles, true);
    });
  }
  for (std::size_t i = 0; i < out.size(); ++i) {  // the workers send the geometry only
    out[i].name = programs[i].name;
    out[i].path = programs[i].path;
    out[i].region = programs[i].region;
  }
  if (report) {
    *report = CsgReport{};
    report->regions = out.size();
    for (const RegionMesh& r : out) {
      report->empty_regions += r.mesh.triangles.empty();
      report->booleans += r.booleans;
      report->booleans_skipped += r.booleans_skipped;
      report->booleans_failed += r.booleans_failed;
      report->triangles += r.mesh.triangles.size();
      report->triangles_tessellated += r.triangles_tessellated;
      report->open_regions += !r.closed;
      report->abandoned_regions += !r.failure.empty();
      if (!r.failure.empty()) report->abandoned.push_back(r.name + ": " + r.failure);
    }
    for (const RegionProgram& p : programs) report->solids_tessellated += p.leaves.size();
    report->duplicate_regions = duplicates;
  }
  return out;
}

}  // namespace mv::brlcad
