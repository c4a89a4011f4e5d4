// cad/primitives_internal.h
// Shared between cad/primitives.cc (tolerances, mesh checks, the polyhedral kinds) and
// cad/primitives_curved.cc (tgc, ell, tor, pipe). Not part of the interface.
#pragma once

#include <string>

#include "cad/primitives.h"

namespace mv::brlcad::detail {

inline constexpr double kPi = 3.14159265358979323846;

// Throws InputError(solid.name, "line N" or "", "<kind>: <what>").
[[noreturn]] void fail(const Solid& solid, const std::string& what);

// A unit vector perpendicular to `t` (t need not be unit, must be non-zero).
Eigen::Vector3d any_perpendicular(const Eigen::Vector3d& t);

// Appends a vertex and returns its index.
int add_vertex(TriangleMesh& mesh, const Eigen::Vector3d& p);
// Appends triangle (a, b, c) unless two of its indices are equal (a welded seam).
void add_triangle(TriangleMesh& mesh, int a, int b, int c);
// Reverses every triangle (the mesh was built inside out).
void flip(TriangleMesh& mesh);

TriangleMesh tessellate_tgc(const Solid& solid, const Tgc& tgc, const TessellationTolerance& tol);
TriangleMesh tessellate_bored_tgc(const Solid& solid, const Tgc& tgc, double base_fraction, double top_fraction,
                                  const TessellationTolerance& tol);
TriangleMesh tessellate_ell(const Solid& solid, const Ell& ell, const TessellationTolerance& tol);
TriangleMesh tessellate_tor(const Solid& solid, const Tor& tor, const TessellationTolerance& tol);
TriangleMesh tessellate_pipe(const Solid& solid, const Pipe& pipe, const TessellationTolerance& tol);

}  // namespace mv::brlcad::detail
