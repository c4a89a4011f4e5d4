#include "match/match_error.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "geometry/error.h"
#include "geometry/pinhole.h"

namespace mv {

const char* to_string(RangeMatchKind k) {
  switch (k) {
    case RangeMatchKind::fit: return "fit";
    case RangeMatchKind::omission: return "omission";
    case RangeMatchKind::occluded: return "occluded";
    case RangeMatchKind::unexplained: return "unexplained";
  }
  return "?";
}

GradientImage make_gradient_image(const cv::Mat& image, const OpticalTermOptions& options) {
  GradientImage out;
  if (image.empty()) return out;
  cv::Mat grey;
  if (image.channels() == 3) {
    cv::cvtColor(image, grey, cv::COLOR_RGB2GRAY);
  } else if (image.channels() == 4) {
    cv::cvtColor(image, grey, cv::COLOR_RGBA2GRAY);
  } else {
    grey = image;
  }
  cv::Mat f;
  // 16-bit thermal images are brought to the 8-bit grey scale so that one set of
  // defaults serves both; the saturation is relative to the image anyway.
  grey.convertTo(f, CV_32F, grey.depth() == CV_16U ? 255.0 / 65535.0 : 1.0);
  if (options.blur_px > 0) cv::GaussianBlur(f, f, cv::Size(), options.blur_px, options.blur_px, cv::BORDER_REPLICATE);
  cv::Mat gx, gy;
  cv::Sobel(f, gx, CV_32F, 1, 0, 3, 1.0 / 8.0, 0, cv::BORDER_REPLICATE);
  cv::Sobel(f, gy, CV_32F, 0, 1, 3, 1.0 / 8.0, 0, cv::BORDER_REPLICATE);
  cv::merge(std::vector<cv::Mat>{gx, gy}, out.g);
  out.width = image.cols;
  out.height = image.rows;

  std::vector<float> mag(static_cast<std::size_t>(gx.total()));
  std::size_t i = 0;
  for (int v = 0; v < gx.rows; ++v)
    for (int u = 0; u < gx.cols; ++u) mag[i++] = std::hypot(gx.at<float>(v, u), gy.at<float>(v, u));
  const double q = std::clamp(options.saturation_quantile, 0.0, 1.0);
  const std::size_t k = std::min(mag.size() - 1, static_cast<std::size_t>(q * static_cast<double>(mag.size() - 1)));
  std::nth_element(mag.begin(), mag.begin() + static_cast<std::ptrdiff_t>(k), mag.end());
  // A floor keeps a flat (featureless) image from turning noise into full scores.
  out.saturation = std::max(static_cast<double>(mag[k]), 0.5);
  return out;
}

Eigen::Vector2d sample_gradient(const GradientImage& image, const Eigen::Vector2d& pixel) {
  const double u = pixel.x(), v = pixel.y();
  if (!(u >= 0 && v >= 0 && u <= image.width - 1 && v <= image.height - 1)) return Eigen::Vector2d::Zero();
  const int u0 = std::min(static_cast<int>(u), image.width - 2), v0 = std::min(static_cast<int>(v), image.height - 2);
  const double fu = u - u0, fv = v - v0;
  const cv::Vec2f* r0 = image.g.ptr<cv::Vec2f>(v0);
  const cv::Vec2f* r1 = image.g.ptr<cv::Vec2f>(v0 + 1);
  const cv::Vec2f a = r0[u0] * static_cast<float>((1 - fu) * (1 - fv)) + r0[u0 + 1] * static_cast<float>(fu * (1 - fv)) +
                      r1[u0] * static_cast<float>((1 - fu) * fv) + r1[u0 + 1] * static_cast<float>(fu * fv);
  return {a[0], a[1]};
}

namespace {

void check_size(const cv::Mat& image, const Pinhole& k, const std::string& what) {
  if (!image.empty() && (image.cols != k.width || image.rows != k.height))
    throw InputError("<match>", what,
                     "image is " + std::to_string(image.cols) + "x" + std::to_string(image.rows) +
                         " but the sensor is " + std::to_string(k.width) + "x" + std::to_string(k.height));
}

// The range sensor's pinhole sampled n times finer: sub-pixel (n u + k, n v + l) looks
// along the ray of pixel (u + (k + 0.5)/n - 0.5, v + (l + 0.5)/n - 0.5), the footprint
// pattern of the simulated first-pulse LADAR.
Pinhole footprint_pinhole(const Pinhole& k, int n) {
  Pinhole s = k;
  s.su = k.su * n;
  s.sv = k.sv * n;
  s.tu = k.tu * n + 0.5 * (n - 1);
  s.tv = k.tv * n + 0.5 * (n - 1);
  s.width = k.width * n;
  s.height = k.height * n;
  return s;
}

}  // namespace

MatchError::MatchError(const FeaturePredictor& predictor, Hypothesis start, const MatchData& data,
                       MatchErrorOptions options)
    : predictor_(&predictor), start_(std::move(start)), options_(options) {
  const MatchWeights& w = options_.weights;
  if (start_.color && !data.color.empty() && w.color > 0) {
    check_size(data.color, start_.rig.sensor(*start_.color).intrinsics, "color");
    color_grad_ = make_gradient_image(data.color, options_.optical);
    use_color_ = true;
  }
  if (start_.thermal && !data.thermal.empty() && w.flir > 0) {
    check_size(data.thermal, start_.rig.sensor(*start_.thermal).intrinsics, "thermal");
    OpticalTermOptions fo = options_.optical;
    if (fo.flir_blur_px >= 0) fo.blur_px = fo.flir_blur_px;
    flir_grad_ = make_gradient_image(data.thermal, fo);
    use_flir_ = true;
  }
  if (start_.range && data.range && w.range > 0) {
    const Pinhole& k = start_.rig.sensor(*start_.range).intrinsics;
    if (data.range->width != k.width || data.range->height != k.height ||
        data.range->range_m.size() != static_cast<std::size_t>(k.width) * static_cast<std::size_t>(k.height))
      throw InputError("<match>", "range", "range image size differs from the range sensor's");
    range_ = data.range;
    use_range_ = true;
  }
}

double MatchError::range_term(const Rig& rig, ErrorTerms& counts, std::vector<MatchedRangePixel>* details) const {
  const RangeTermOptions& o = options_.range;
  const Pinhole& k = rig.sensor(*start_.range).intrinsics;
  const int n = std::max(1, o.footprint_samples);
  const SampledSurface s =
      predictor_->sample_surface(footprint_pinhole(k, n), rig.sensor_from_world(*start_.range), start_.world_from_model);
  const int w = k.width, h = k.height;
  // Nearest model range per LADAR pixel over its footprint (first pulse).
  std::vector<float> model(static_cast<std::size_t>(w) * static_cast<std::size_t>(h),
                           std::numeric_limits<float>::infinity());
  int umin = w, umax = -1, vmin = h, vmax = -1;
  double rmin = std::numeric_limits<double>::infinity(), rmax = -rmin;
  for (const SurfaceSample& ss : s.samples) {
    const int u = ss.u / n, v = ss.v / n;
    if (u < 0 || v < 0 || u >= w || v >= h) continue;
    float& m = model[static_cast<std::size_t>(v) * w + u];
    m = std::min(m, static_cast<float>(ss.range_m));
    umin = std::min(umin, u), umax = std::max(umax, u), vmin = std::min(vmin, v), vmax = std::max(vmax, v);
    rmin = std::min(rmin, ss.range_m), rmax = std::max(rmax, ss.range_m);
  }
  counts.range_pixels = 0;
  counts.range_unexplained = 0;
  if (umax < 0) return 1.0;
  if (o.ground_plane) {
    // The ground the object rests on: the plane y = bbox_min.y of the model frame (its
    // lowest point; the frame moves with the hypothesis, so pitch and roll tilt it). A
    // footprint ray under the object's lower edge returns from the ground in front of
    // it, nearer than the object: the first pulse there is ground, not object. Without
    // it the object's bottom LADAR row scored "data in front" (cost >= occluded_cost)
    // at the truth, and the search rolled and slid the object by ~1.5 LADAR px to shed
    // that row.
    const Model& mdl = predictor_->model();
    const Rigid3 sensor_from_model = rig.sensor_from_world(*start_.range) * start_.world_from_model;
    const Eigen::Vector3d normal = sensor_from_model.rotate(Eigen::Vector3d::UnitY());
    const Eigen::Vector3d centre = sensor_from_model * Eigen::Vector3d(0, mdl.bbox_min().y(), 0);
    const double plane = normal.dot(centre);  // n . x = plane on the ground, sensor frame
    // Only ground near the object (its footprint radius x 3) stands in for the terrain.
    const Eigen::Vector3d sz = mdl.size();
    const double near2 = std::pow(1.5 * std::hypot(sz.x(), sz.z()), 2);
    const Pinhole fine = footprint_pinhole(k, n);
    for (int v = vmin; v <= vmax; ++v)
      for (int u = umin; u <= umax; ++u) {
        float& m = model[static_cast<std::size_t>(v) * w + u];
        if (!std::isfinite(m)) continue;
        for (int a = 0; a < n; ++a)
          for (int b = 0; b < n; ++b) {
            const Eigen::Vector3d d = pixel_to_ray(fine, Eigen::Vector2d(u * n + b, v * n + a));
            const double nd = normal.dot(d);
            if (std::abs(nd) < 1e-12) continue;
            const double t = plane / nd;
            if (!(t > 0) || t >= m) continue;
            if ((t * d - centre).squaredNorm() > near2) continue;
            m = static_cast<float>(t);
          }
      }
  }
  const double tau2 = o.tau_m * o.tau_m;
  const std::vector<float>& data = range_->range_m;
  double cost = 0;
  const int u0 = std::max(0, umin - o.window_px), u1 = std::min(w - 1, umax + o.window_px);
  const int v0 = std::max(0, vmin - o.window_px), v1 = std::min(h - 1, vmax + o.window_px);
  const double lo = rmin - o.tau_m, hi = rmax + o.tau_m;
  for (int v = v0; v <= v1; ++v) {
    for (int u = u0; u <= u1; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * w + u;
      const float m = model[i];
      const double d = data[i];
      if (std::isfinite(m)) {
        ++counts.range_pixels;
        double c;
        RangeMatchKind kind;
        if (!std::isfinite(d)) {
          c = 1.0, kind = RangeMatchKind::omission;
        } else {
          const double r = d - m;
          c = r * r / (r * r + tau2);
          if (r < 0 && c >= o.occluded_cost) {
            const double behind = std::max(0.0, -r / o.tau_m - 1.0);  // taus beyond the cap's onset
            c = std::min(std::max(o.occluded_cost, o.occluded_max), o.occluded_cost + o.occluded_slope * behind);
            kind = RangeMatchKind::occluded;
          } else {
            kind = (r > o.tau_m) ? RangeMatchKind::omission : RangeMatchKind::fit;
          }
        }
        cost += c;
        if (details) details->push_back({u, v, m, d, kind, c});
      } else if (std::isfinite(d) && d >= lo && d <= hi) {
        ++counts.range_unexplained;
        cost += o.unexplained_cost;
        if (details) details->push_back({u, v, kNoTerm, d, RangeMatchKind::unexplained, o.unexplained_cost});
      }
    }
  }
  const int total = counts.range_pixels + counts.range_unexplained;
  return total > 0 ? cost / total : 1.0;
}

double MatchError::optical_term(const GradientImage& image, std::size_t sensor, const Rig& rig, bool internal_edges,
                                int& samples, int& edge_count, std::vector<MatchedEdge>* details,
                                double polarity) const {
  const OpticalTermOptions& o = options_.optical;
  const RigSensor& rs = rig.sensor(sensor);
  const PredictedEdges pe =
      predictor_->predict_edges(rs.intrinsics, rig.sensor_from_world(sensor), start_.world_from_model, options_.edges);
  const double inv_sat = 1.0 / image.saturation;
  const double spacing = std::max(0.25, o.sample_spacing_px);
  double score = 0;
  samples = 0;
  edge_count = 0;
  for (const PredictedEdge& e : pe.edges) {
    if (!internal_edges && e.kind == EdgeKind::internal) continue;
    ++edge_count;
    const Eigen::Vector2d d = e.b_pixel - e.a_pixel;
    const double len = d.norm();
    if (!std::isfinite(len)) continue;
    const Eigen::Vector2d& nrm = e.outward_normal_pixel;
    const int ns = std::max(1, static_cast<int>(std::lround(len / spacing)));
    double edge_score = 0;
    int edge_samples = 0;
    std::vector<double> offsets;
    for (int j = 0; j < ns; ++j) {
      const Eigen::Vector2d p = e.a_pixel + d * ((j + 0.5) / ns);
      // Samples within a pixel of the border have no full gradient stencil.
      if (!(p.x() >= 1 && p.y() >= 1 && p.x() <= image.width - 2 && p.y() <= image.height - 2)) continue;
      const Eigen::Vector2d g = sample_gradient(image, p);
      const double gn = g.dot(nrm);
      // Internal edges have no defined polarity: unsigned there.
      const double across = (polarity == 0 || e.kind == EdgeKind::internal)
                                ? std::abs(gn)
                                : std::max(0.0, -polarity * gn) + o.flir_reverse_weight * std::max(0.0, polarity * gn);
      const double along = std::abs(g.x() * nrm.y() - g.y() * nrm.x());
      const double s = std::tanh(std::max(0.0, across - o.tangential_weight * along) * inv_sat);
      edge_score += s;
      ++edge_samples;
      if (details) {
        double best = -1, best_t = 0;
        for (double t = -o.match_search_px; t <= o.match_search_px + 1e-9; t += 0.5) {
          const double g = std::abs(sample_gradient(image, p + t * nrm).dot(nrm));
          if (g > best + 1e-9 || (std::abs(g - best) <= 1e-9 && std::abs(t) < std::abs(best_t))) best = g, best_t = t;
        }
        offsets.push_back(best_t);
      }
    }
    score += edge_score;
    samples += edge_samples;
    if (details && edge_samples > 0) {
      std::nth_element(offsets.begin(), offsets.begin() + static_cast<std::ptrdiff_t>(offsets.size() / 2), offsets.end());
      const double off = offsets[offsets.size() / 2];
      details->push_back({e.edge, e.kind, e.a_pixel, e.b_pixel, e.a_pixel + off * nrm, e.b_pixel + off * nrm,
                          edge_score / edge_samples});
    }
  }
  return samples > 0 ? 1.0 - score / samples : 1.0;
}

ErrorTerms MatchError::evaluate_rig(const Rig& rig, MatchDetails* details) const {
  ErrorTerms t;
  const MatchWeights& w = options_.weights;
  double sum = 0, wsum = 0;
  if (use_range_) {
    t.range = range_term(rig, t, details ? &details->range : nullptr);
    sum += w.range * t.range, wsum += w.range;
  }
  if (use_color_) {
    t.color = optical_term(color_grad_, *start_.color, rig, options_.optical.color_internal_edges, t.color_samples, t.color_edges,
                           details ? &details->color : nullptr);
    sum += w.color * t.color, wsum += w.color;
  }
  if (use_flir_) {
    t.flir = optical_term(flir_grad_, *start_.thermal, rig, options_.optical.flir_internal_edges, t.flir_samples, t.flir_edges,
                          details ? &details->flir : nullptr, options_.optical.flir_polarity);
    sum += w.flir * t.flir, wsum += w.flir;
  }
  t.total = wsum > 0 ? sum / wsum : 1.0;
  return t;
}

ErrorTerms MatchError::evaluate(const MatchParams& p, MatchDetails* details) const {
  return evaluate_rig(start_.rig_at(p), details);
}

}  // namespace mv
