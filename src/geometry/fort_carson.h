// geometry/fort_carson.h
// The sensors of the November 1993 Fort Carson data collection (paper Table 1, §3.2).
#pragma once

#include "geometry/pinhole.h"

namespace mv::fort_carson {

Pinhole color();  // 720 x 480, su 978, sv 947, tu 345.0, tv 227.8
Pinhole flir();   // 256 x 256, su 580, sv 630, tu 127.5, tv 127.5
Pinhole ladar();  // 120 x 24,  su 440, sv 400, tu 59.5,  tv 11.5

// LADAR raw counts: range_ft = raw * kLadarMaxRangeFt / kLadarMaxRaw (§3.2).
inline constexpr double kLadarMaxRangeFt = 1074.0;
inline constexpr int kLadarMaxRaw = 4095;
inline constexpr double kLadarSigmaFt = 1.0;  // standard deviation of a range measurement
inline constexpr double kMetresPerFoot = 0.3048;

}  // namespace mv::fort_carson
