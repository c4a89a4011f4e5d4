// fuzz/fuzz_brep.cc: the BREP builder (model/import.h build_brep) on a triangle soup
// decoded from the input with FuzzedDataProvider: a few options, the surfaces, the
// vertex positions (mostly on a small integer grid, so coplanar neighbours, welds,
// shared and fin edges are common; sometimes any double, NaN and infinity included),
// the triangles (indices slightly out of range now and then) and their surfaces.
#include <fuzzer/FuzzedDataProvider.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "fuzz/fuzz_support.h"
#include "model/import.h"

namespace {

double coordinate(FuzzedDataProvider& in, bool raw) {
  if (raw) return in.ConsumeFloatingPoint<double>();
  // A grid of quarter units in [-4, 4], nudged off it now and then (weld tolerance).
  double x = in.ConsumeIntegralInRange<int>(-16, 16) * 0.25;
  if (in.ConsumeIntegralInRange<int>(0, 15) == 0) x += in.ConsumeIntegralInRange<int>(-3, 3) * 1e-6;
  return x;
}

double option(FuzzedDataProvider& in, double usual) {
  switch (in.ConsumeIntegralInRange<int>(0, 7)) {
    case 0: return in.ConsumeFloatingPoint<double>();
    case 1: return in.ConsumeFloatingPointInRange<double>(0.0, 2.0 * usual + 1.0);
    default: return usual;
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  FuzzedDataProvider in(data, size);
  mv::ImportOptions options;
  options.merge_angle_deg = option(in, options.merge_angle_deg);
  options.coplanar_tolerance_m = option(in, options.coplanar_tolerance_m);
  options.weld_tolerance_m = option(in, options.weld_tolerance_m);
  const bool raw = in.ConsumeIntegralInRange<int>(0, 7) == 0;

  std::vector<mv::Surface> surfaces(in.ConsumeIntegralInRange<std::size_t>(0, 4));
  for (std::size_t i = 0; i < surfaces.size(); ++i) surfaces[i].name = "s" + std::to_string(i);

  std::vector<Eigen::Vector3d> positions(in.ConsumeIntegralInRange<std::size_t>(0, 64));
  for (Eigen::Vector3d& p : positions) p = {coordinate(in, raw), coordinate(in, raw), coordinate(in, raw)};

  const int n = static_cast<int>(positions.size());
  const int ns = static_cast<int>(surfaces.size());
  std::vector<std::array<int, 3>> triangles;
  std::vector<int> triangle_surface;
  while (in.remaining_bytes() > 0 && triangles.size() < 256) {
    // Mostly in range; -1 and n test the index checks.
    triangles.push_back({in.ConsumeIntegralInRange<int>(-1, n), in.ConsumeIntegralInRange<int>(-1, n),
                         in.ConsumeIntegralInRange<int>(-1, n)});
    triangle_surface.push_back(in.ConsumeIntegralInRange<int>(-1, ns));
  }
  // Now and then one surface index too few (the size check).
  if (!triangle_surface.empty() && triangle_surface.back() == -1 && triangles.size() % 2 == 1) triangle_surface.pop_back();

  try {
    mv::ImportReport report;
    const mv::Model model =
        mv::build_brep("fuzz", positions, triangles, triangle_surface, surfaces, options, &report);
    mv_fuzz::accepted("brep");
  } catch (const mv::InputError& e) {
    mv_fuzz::rejected(e);
  }
  return 0;
}
