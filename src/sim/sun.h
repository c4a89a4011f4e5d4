// sim/sun.h
// A simple solar model: the sun's direction from local solar time, day of year and
// latitude (declination by the cosine approximation, no equation of time, no
// refraction). Good to about a degree — plenty for shading and solar load.
//
// Site frame S (the simulator's terrain frame): +x east, +y up, +z south, metres.
#pragma once

#include <Eigen/Core>

namespace mv {

// Fort Carson, Colorado (the paper's November 1993 data collection, §1-2).
inline constexpr double kFortCarsonLatitudeDeg = 38.7;
inline constexpr int kFortCarsonDayOfYear = 319;  // 15 November

struct Sun {
  Eigen::Vector3d direction_in_site = Eigen::Vector3d::UnitY();  // unit, toward the sun, site frame S
  double elevation_rad = 0;  // above the horizon; negative at night
  double azimuth_rad = 0;    // compass bearing: 0 north, pi/2 east
  bool is_up() const { return elevation_rad > 0; }
};

// hours: local solar time in [0, 24) (12 = solar noon); day_of_year: 1..366;
// latitude_rad: north positive. Declination = -23.44 deg cos(2 pi (day + 10) / 365);
// hour angle H = 15 deg (hours - 12); in east/north/up components the sun is
// (-cos d sin H, cos(lat) sin d - sin(lat) cos d cos H, sin(lat) sin d + cos(lat) cos d cos H).
Sun sun_position(double hours, int day_of_year, double latitude_rad);

}  // namespace mv
