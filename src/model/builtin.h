// model/builtin.h
// Procedural vehicle models at true size (metres), so ModelView runs with no
// files. Each has named parts (surfaces) with materials for the simulators:
//   "apc"   — a tracked armoured personnel carrier like the M113 (about 4.9 x 2.7 x 2.5 m)
//   "tank"  — a tracked tank with turret and gun (hull about 7.9 x 3.7 m)
//   "truck" — a wheeled cargo truck like the M35 (about 6.7 x 2.4 x 2.9 m)
// Sizes are length (x) x width (z) x height (y); the tank is 9.9 m long with its
// gun forward, 2.4 m high. Parts (Surface names), each one or more closed convex
// solids with outward (counter-clockwise) triangles; solids of different parts may
// touch or interpenetrate (no boolean union), so faces of one part can be hidden
// inside another:
//   apc:   hull, engine_deck (front right), exhaust (right side), tracks, cupola
//   tank:  hull, turret, gun, engine_deck (rear), exhaust (rear), tracks
//   truck: hull (chassis frame), engine (bonnet, front), cab, windscreen (glass),
//          cargo_bed, wheels (6), exhaust (stack behind the cab)
// Thermal roles: engine +30 K, exhaust +80 K, running gear (tracks, wheels) +10 K,
// the rest passive; glass has low emissivity. Model frame of model.h (+x forward,
// +y up, +z right, origin at the bounding-box centre, ground at y = -size().y()/2).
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
