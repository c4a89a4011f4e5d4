// sim_preview: renders one frame per built-in vehicle into a folder as viewable PNGs
// (colour, FLIR, LADAR range with a palette, upscaled; masks), for looking at the
// simulator's output. Usage: sim_preview OUT_DIR [seed] [time_hours] [range_m] [heading_deg]
#include <cstdio>
#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <string>
#include <tuple>

#include "geometry/error.h"
#include "model/builtin.h"
#include "sensor/image.h"
#include "sim/simulate.h"

namespace {

// Range image for people: near = warm colours, far = cool, no return = black; each
// LADAR pixel drawn as a 6 x 6 block so the 120 x 24 image is 720 x 144.
cv::Mat range_preview(const mv::RangeImage& r, double near_m, double far_m) {
  cv::Mat grey(r.height, r.width, CV_8UC1), valid(r.height, r.width, CV_8UC1);
  for (int v = 0; v < r.height; ++v)
    for (int u = 0; u < r.width; ++u) {
      const float d = r.at(u, v);
      valid.at<std::uint8_t>(v, u) = std::isfinite(d) ? 255 : 0;
      const double t = std::isfinite(d) ? std::clamp((d - near_m) / (far_m - near_m), 0.0, 1.0) : 0.0;
      grey.at<std::uint8_t>(v, u) = static_cast<std::uint8_t>(255 * (1 - t));
    }
  cv::Mat bgr;
  cv::applyColorMap(grey, bgr, cv::COLORMAP_JET);
  bgr.setTo(cv::Scalar(0, 0, 0), valid == 0);
  cv::Mat big, rgb;
  cv::resize(bgr, big, cv::Size(), 6, 6, cv::INTER_NEAREST);
  cv::cvtColor(big, rgb, cv::COLOR_BGR2RGB);
  return rgb;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: sim_preview OUT_DIR [seed] [time_hours] [range_m] [heading_deg]\n");
    return 2;
  }
  try {
    const std::string out = argv[1];
    std::filesystem::create_directories(out);
    mv::SimOptions o;
    if (argc > 2) o.seed = std::stoull(argv[2]);
    if (argc > 3) o.time_hours = std::stod(argv[3]);
    if (argc > 4) o.range_m = std::stod(argv[4]);
    if (argc > 5) o.heading_rad = std::stod(argv[5]) * M_PI / 180;
    for (const auto& name : mv::builtin_model_names()) {
      o.vehicles[0].builtin = name;
      const mv::SimFrame f = mv::simulate_frame(o);
      const std::string p = out + "/" + name + "-";
      mv::save_image(p + "color.png", f.color.rgb);
      mv::save_image(p + "flir.png", f.thermal.image);
      mv::save_image(p + "ladar.png", range_preview(f.range.measured, o.range_m - 30, o.range_m + 120));
      mv::save_image(p + "mask-color.png", f.color.mask * 255);
      // 4x zoom around the vehicle's projected centre in colour and FLIR.
      for (const auto& [img, idx, half_w, half_h] :
           {std::tuple{f.color.rgb, f.color_sensor, 90, 45}, std::tuple{f.thermal.image, f.thermal_sensor, 40, 20}}) {
        const auto c = mv::project(f.rig.sensor(idx).pinhole(), f.rig.sensor_from_world(idx) * Eigen::Vector3d::Zero());
        if (!c) continue;
        cv::Rect roi(static_cast<int>(c->x()) - half_w, static_cast<int>(c->y()) - half_h, 2 * half_w, 2 * half_h);
        roi &= cv::Rect(0, 0, img.cols, img.rows);
        cv::Mat zoom;
        cv::resize(img(roi), zoom, cv::Size(), 4, 4, cv::INTER_NEAREST);
        mv::save_image(p + (idx == f.color_sensor ? "zoom-color.png" : "zoom-flir.png"), zoom);
      }
      std::printf("%s: depression %.2f deg, sun elevation %.1f deg, rays %zu/%zu/%zu, flir gain %.1f..%.1f K\n",
                  name.c_str(), f.depression_rad * 180 / M_PI, f.sun.elevation_rad * 180 / M_PI, f.color.rays,
                  f.thermal.rays, f.range.rays, f.thermal.gain_low_k, f.thermal.gain_high_k);
    }
  } catch (const mv::InputError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  }
  return 0;
}
