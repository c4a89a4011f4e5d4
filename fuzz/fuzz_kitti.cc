// fuzz/fuzz_kitti.cc: the KITTI calibration and label readers (io/kitti.h) on arbitrary
// text; the first byte picks which. An accepted calibration must project a point, an
// accepted label give its box's corners.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "fuzz/fuzz_support.h"
#include "io/kitti.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const std::string_view text(reinterpret_cast<const char*>(data + 1), size - 1);
  try {
    if (data[0] % 2 == 0) {
      const mv::KittiCalib calib = mv::parse_kitti_calib(text, "calib.txt");
      for (int camera = 0; camera < 4; ++camera) (void)calib.project_velo(camera, {10, 1, -1});
    } else {
      for (const mv::KittiObject& o : mv::parse_kitti_labels(text, "label.txt")) (void)o.corners_in_rect();
    }
    mv_fuzz::accepted("kitti");
  } catch (const mv::InputError& e) {
    mv_fuzz::rejected(e);
  }
  return 0;
}
