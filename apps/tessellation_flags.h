// apps/tessellation_flags.h
// --tolerance-obj / --tolerance-rel / --tolerance-abs / --tolerance-normal: a BRL-CAD database's
// tessellation tolerance (docs/brlcad.md), shared by the commands that import a model
// file (info, simulate).
#pragma once

#include <CLI/CLI.hpp>
#include <cmath>
#include <optional>
#include <string>

#include "geometry/error.h"
#include "model/import.h"

namespace mv::app {

struct TessellationFlags {
  std::optional<double> object_relative, relative, absolute_mm, normal_deg;

  void add_to(CLI::App* command) {
    command->add_option("--tolerance-obj", object_relative,
                        "BRL-CAD model: a chord's distance from the surface relative to the object's size "
                        "(its bounding box diagonal; default 5e-5; 0 = unset)");
    command->add_option("--tolerance-rel", relative,
                        "BRL-CAD model: that distance relative to the curve's own radius (default unset)");
    command->add_option("--tolerance-abs", absolute_mm, "BRL-CAD model: that distance in millimetres (default unset)");
    command->add_option("--tolerance-normal", normal_deg,
                        "BRL-CAD model: the angle between neighbouring facets, degrees (default unset)");
  }
  bool given() const { return object_relative || relative || absolute_mm || normal_deg; }
  // Sets the tolerances given; throws InputError("<command line>", ...) when the model
  // is not a BRL-CAD database or a value is negative or not finite.
  void apply(ImportOptions& options, const std::string& model_path) const {
    if (!given()) return;
    if (!is_brlcad_database(model_path))
      throw InputError("<command line>", "--tolerance-obj/--tolerance-rel/--tolerance-abs/--tolerance-normal",
                       "is for a BRL-CAD model (.asc), not " + model_path);
    const auto set = [](const std::optional<double>& v, double& field, const char* flag) {
      if (!v) return;
      if (!(std::isfinite(*v) && *v >= 0)) throw InputError("<command line>", flag, "must be a finite number >= 0");
      field = *v;
    };
    set(object_relative, options.brlcad_tolerance_object_relative, "--tolerance-obj");
    set(relative, options.brlcad_tolerance_relative, "--tolerance-rel");
    set(absolute_mm, options.brlcad_tolerance_absolute_mm, "--tolerance-abs");
    set(normal_deg, options.brlcad_tolerance_normal_deg, "--tolerance-normal");
  }
};

}  // namespace mv::app
