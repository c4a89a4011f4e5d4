// cad/csg_workers.h (internal to cad/)
// Region evaluations run in worker processes, so that a boolean the geometry kernel
// cannot finish costs that one region, not the import: CGAL 5.5's corefinement loops
// forever on some inputs (two boxes of the M35, region r737: a non-manifold result),
// and can crash or exhaust memory on others. A worker that dies, or takes longer than
// the limit on one region, is killed and replaced; that region is then evaluated here
// by `fallback`, which must not call the kernel. POSIX (fork, socketpair).
#pragma once

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "cad/csg.h"

namespace mv::brlcad::detail {

struct WorkerLimits {
  int workers = 1;                 // processes at once (>= 1)
  double seconds_per_region = 30;  // wall time one region may take (> 0)
  std::size_t memory_bytes = 0;    // address space a worker may add to what it inherits (0: no limit)
};

// results[i] = evaluate(i) for i in [0, n), computed in forked workers; where a worker
// fails on i, results[i] = fallback(i, why) computed in this process. An InputError
// thrown by evaluate (a degenerate solid, a limit passed) is thrown again here, with its
// file and message, once the workers are stopped.
std::vector<RegionMesh> evaluate_in_workers(std::size_t n, const std::function<RegionMesh(std::size_t)>& evaluate,
                                            const std::function<RegionMesh(std::size_t, const std::string&)>& fallback,
                                            const WorkerLimits& limits);

}  // namespace mv::brlcad::detail
