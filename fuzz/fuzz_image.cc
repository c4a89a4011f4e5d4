// fuzz/fuzz_image.cc: the image reader (sensor/image.h read_image_file, which
// load_image uses) on an arbitrary file. OpenCV picks the decoder by content, so one
// harness covers PNG, JPEG, TIFF, BMP, PNM, ...; the file is named .png.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz/fuzz_support.h"
#include "sensor/image.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = mv_fuzz::write_input(data, size, "input.png");
  try {
    const cv::Mat image = mv::read_image_file(path);
    mv_fuzz::accepted("image");
  } catch (const mv::InputError& e) {
    mv_fuzz::rejected(e);
  }
  return 0;
}
