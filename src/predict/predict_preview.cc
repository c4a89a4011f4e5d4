// predict_preview: draws the predicted edges of a built-in vehicle, seen by the Fort
// Carson colour camera, into a 720 x 480 PNG for looking at: silhouette runs red,
// internal runs green, each with a short tick along its outward image normal; with
// "all", every model edge is first drawn in dark grey so hidden-line removal shows.
// Usage: predict_preview OUT.png [model=apc] [range_m=30] [heading_deg=30]
//                                [depression_deg=8] [all]
#include <cstdio>
#include <cstdlib>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

#include "geometry/error.h"
#include "model/builtin.h"
#include "predict/features.h"
#include "sensor/rig.h"

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s OUT.png [model] [range_m] [heading_deg] [depression_deg] [all]\n", argv[0]);
    return 2;
  }
  try {
    const std::string out = argv[1];
    const std::string name = argc > 2 ? argv[2] : "apc";
    const double range = argc > 3 ? std::atof(argv[3]) : 30.0;
    const double deg = 3.14159265358979323846 / 180.0;
    const double heading = (argc > 4 ? std::atof(argv[4]) : 30.0) * deg;
    const double depression = (argc > 5 ? std::atof(argv[5]) : 8.0) * deg;
    const bool all = argc > 6 && std::string(argv[6]) == "all";

    const mv::Model model = mv::builtin_model(name);
    mv::Rig rig = mv::fort_carson_rig();
    rig.set_platform_from_world(mv::standoff_platform_from_world(range, heading, depression));
    const mv::Pinhole& k = rig.sensor(0).pinhole();
    const mv::Rigid3 color_from_world = rig.sensor_from_world(0);

    const mv::FeaturePredictor predictor(model);
    const mv::PredictedEdges edges = predictor.predict_edges(k, color_from_world, mv::Rigid3::identity());

    cv::Mat img(k.height, k.width, CV_8UC3, cv::Scalar(40, 40, 40));
    const auto pt = [](const Eigen::Vector2d& p) { return cv::Point2d(p.x(), p.y()); };
    // Sub-pixel drawing: 4 fractional bits.
    const auto line = [&](const Eigen::Vector2d& a, const Eigen::Vector2d& b, const cv::Scalar& c, int w) {
      cv::line(img, pt(a * 16.0), pt(b * 16.0), c, w, cv::LINE_AA, 4);
    };
    if (all)
      for (const mv::Edge& e : model.edges) {
        const auto a = mv::project(k, color_from_world * model.vertices[e.v0]);
        const auto b = mv::project(k, color_from_world * model.vertices[e.v1]);
        if (a && b) line(*a, *b, cv::Scalar(90, 90, 90), 1);
      }
    for (const mv::PredictedEdge& e : edges.edges) {
      const cv::Scalar colour = e.kind == mv::EdgeKind::silhouette ? cv::Scalar(0, 0, 255) : cv::Scalar(0, 220, 0);
      line(e.a_pixel, e.b_pixel, colour, 1);
      const Eigen::Vector2d mid = 0.5 * (e.a_pixel + e.b_pixel);
      line(mid, mid + 4.0 * e.outward_normal_pixel, cv::Scalar(255, 200, 0), 1);
    }
    if (!cv::imwrite(out, img)) throw mv::InputError(out, "cannot write the PNG");
    std::printf("%s: %zu runs, %zu hidden edges, %zu behind the sensor\n", out.c_str(), edges.edges.size(),
                edges.hidden_edges, edges.behind_sensor);
    return 0;
  } catch (const mv::InputError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  }
}
