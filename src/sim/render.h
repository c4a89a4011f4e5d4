// sim/render.h
// The three sensor simulators, each casting from its own pose in the world's rig
// (SimWorld::rig.sensor_from_world(i)) into the one shared scene.
//
//   colour:  Lambert + hemispherical ambient, ray-traced sun shadows, per-part albedo
//            (Material::albedo, linear RGB), sky gradient, automatic exposure, sRGB
//            8-bit, Gaussian noise. Pixels whose centre ray hits a different mesh than
//            a 4-neighbour's (silhouettes, horizon, clutter edges) get extra jittered
//            rays, averaged: antialiased edges.
//   thermal: a temperature per surface (kelvin): air temperature by time of day + solar
//            load (absorptivity x cos(sun) x sunlit) + internal heat (Material), terrain
//            and clutter by type, sky cold; apparent temperature from
//            eps T^4 + (1 - eps) T_sky^4; Gaussian blur (optics), noise (NETD), then
//            automatic gain: the 1st..99.5th percentile stretched over 8 or 16 bits.
//   range:   n x n rays over each pixel's footprint; the pixel reports the first
//            (nearest) return among them, as a first-pulse LADAR does: always the range
//            of a real surface (no "mixed pixel" range between two surfaces), and an
//            object fills every pixel its silhouette touches. Gaussian noise (sigma), random
//            dropouts, and no return beyond 1074 ft; encoded as 12-bit raw counts
//            (sensor/range_image.h raw_counts: range_ft = raw x 1074 / 4095, raw 0 = no
//            return: sky, beyond the maximum range, or a dropout).
//
// Object-id masks (CV_8UC1, the sensor's size): 0 = background (terrain, clutter,
// sky), i + 1 = vehicle i, taken from the pixel-centre ray (colour, thermal) or the
// first-return sample (range). Every random number is a hash of (seed, sensor, pixel,
// sample) (sim/random.h): output is byte-identical for a seed on any thread count.
#pragma once

#include <cstddef>
#include <opencv2/core.hpp>

#include "sensor/range_image.h"
#include "sim/options.h"
#include "sim/world.h"

namespace mv {

struct ColorRender {
  cv::Mat rgb;   // CV_8UC3, RGB order
  cv::Mat mask;  // CV_8UC1 object ids
  std::size_t rays = 0;  // rays cast (primary, edge samples, shadows)
};

struct ThermalRender {
  cv::Mat image;   // CV_8UC1 or CV_16UC1 (options.thermal_bits), after gain
  cv::Mat kelvin;  // CV_32FC1 apparent temperature before blur, noise and gain (truth)
  cv::Mat mask;    // CV_8UC1 object ids
  double gain_low_k = 0, gain_high_k = 0;  // apparent temperatures mapped to 0 and full scale
  std::size_t rays = 0;
};

struct RangeRender {
  cv::Mat raw;           // CV_16UC1 raw counts as the sensor writes them (0 = no return)
  RangeImage measured;   // raw decoded to metres (what load_range_image gives back)
  RangeImage truth;      // noise-free first-return range, metres; NaN = nothing within range
  cv::Mat mask;          // CV_8UC1 object id of the first-return sample, noise-free: set
                         // where truth has a range, also on dropout pixels; 0 elsewhere
  std::size_t rays = 0;
};

// `sensor` indexes world.rig.sensors(). Throw std::out_of_range for a bad index.
ColorRender render_color(const SimWorld& world, std::size_t sensor, const SimOptions& options);
ThermalRender render_thermal(const SimWorld& world, std::size_t sensor, const SimOptions& options);
RangeRender render_range(const SimWorld& world, std::size_t sensor, const SimOptions& options);

// The raw-count encoding the range simulator writes (Fort Carson: 4095 counts = 1074 ft).
RangeUnits ladar_units();
// A finer encoding for the true range (16-bit counts over the same 1074 ft: 5 mm
// steps), since the millimetre encoding stops at 65.5 m.
RangeUnits truth_range_units();

}  // namespace mv
