#include "geometry/fort_carson.h"

namespace mv::fort_carson {

Pinhole color() { return {978, 947, 345.0, 227.8, 720, 480, {}}; }
Pinhole flir() { return {580, 630, 127.5, 127.5, 256, 256, {}}; }
Pinhole ladar() { return {440, 400, 59.5, 11.5, 120, 24, {}}; }

}  // namespace mv::fort_carson
