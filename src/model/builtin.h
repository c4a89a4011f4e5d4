// model/builtin.h
// Procedural vehicle models at true size (metres), so ModelView runs with no
// files. Each has named parts (surfaces) with materials for the simulators:
//   "apc"   — a tracked armoured personnel carrier like the M113 (about 4.9 x 2.7 x 2.5 m)
//   "tank"  — a tracked tank with turret and gun (hull about 7.9 x 3.7 m)
//   "truck" — a wheeled cargo truck like the M35 (about 6.7 x 2.4 x 2.9 m)
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "model/model.h"

namespace mv {

std::vector<std::string> builtin_model_names();
// Throws InputError("<builtin>", name, "unknown built-in model ...; known: apc, tank, truck").
Model builtin_model(std::string_view name);

}  // namespace mv
