#include "match/match_error.h"

#include <algorithm>
#include <array>
#include <mutex>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "geometry/error.h"
#include "geometry/pinhole.h"
#include "match/flir_from_scene.h"
#include "match/ladar_from_scene.h"

namespace mv {

const char* to_string(RangeMatchKind k) {
  switch (k) {
    case RangeMatchKind::fit: return "fit";
    case RangeMatchKind::omission: return "omission";
    case RangeMatchKind::occluded: return "occluded";
    case RangeMatchKind::unexplained: return "unexplained";
    case RangeMatchKind::ground: return "ground";
  }
  return "?";
}

cv::Mat grey_levels(const cv::Mat& image) {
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
  return f;
}

namespace {

// (d/du, d/dv) of grey f after a Gaussian of sigma grid cells, in grey levels per
// grid cell x per_cell (Sobel / 8).
cv::Mat gradient_of(cv::Mat f, double sigma, double per_cell) {
  if (sigma > 0) cv::GaussianBlur(f, f, cv::Size(), sigma, sigma, cv::BORDER_REPLICATE);
  cv::Mat gx, gy, g;
  cv::Sobel(f, gx, CV_32F, 1, 0, 3, per_cell / 8.0, 0, cv::BORDER_REPLICATE);
  cv::Sobel(f, gy, CV_32F, 0, 1, 3, per_cell / 8.0, 0, cv::BORDER_REPLICATE);
  cv::merge(std::vector<cv::Mat>{gx, gy}, g);
  return g;
}

Eigen::Vector2d bilinear(const cv::Mat& g, double u, double v) {
  if (g.cols < 2 || g.rows < 2) return Eigen::Vector2d::Zero();  // no 2 x 2 stencil
  const int u0 = std::min(static_cast<int>(u), g.cols - 2), v0 = std::min(static_cast<int>(v), g.rows - 2);
  const double fu = u - u0, fv = v - v0;
  const cv::Vec2f* r0 = g.ptr<cv::Vec2f>(v0);
  const cv::Vec2f* r1 = g.ptr<cv::Vec2f>(v0 + 1);
  const cv::Vec2f a = r0[u0] * static_cast<float>((1 - fu) * (1 - fv)) + r0[u0 + 1] * static_cast<float>(fu * (1 - fv)) +
                      r1[u0] * static_cast<float>((1 - fu) * fv) + r1[u0 + 1] * static_cast<float>(fu * fv);
  return {a[0], a[1]};
}

}  // namespace

GradientImage make_gradient_image(const cv::Mat& image, const OpticalTermOptions& options, cv::Rect window) {
  GradientImage out;
  if (image.empty()) return out;
  const cv::Mat f = grey_levels(image);
  out.g = gradient_of(f.clone(), options.blur_px, 1.0);
  out.width = image.cols;
  out.height = image.rows;

  const int scale = std::max(1, options.gradient_upsample);
  const cv::Rect all(0, 0, image.cols, image.rows);
  window = window.empty() ? all : (window & all);
  if (scale > 1 && !window.empty()) {
    // The window with a border for the blur and Sobel stencils, upsampled, then the
    // border cut off again.
    const int border = static_cast<int>(std::ceil(3 * options.blur_px)) + 3;
    const cv::Rect outer = cv::Rect(window.x - border, window.y - border, window.width + 2 * border,
                                    window.height + 2 * border) & all;
    cv::Mat up;
    cv::resize(f(outer), up, cv::Size(outer.width * scale, outer.height * scale), 0, 0, cv::INTER_CUBIC);
    const cv::Mat g = gradient_of(up, options.blur_px * scale, scale);
    const cv::Rect inner((window.x - outer.x) * scale, (window.y - outer.y) * scale, window.width * scale,
                         window.height * scale);
    out.g_fine = g(inner).clone();
    out.scale = scale;
    out.window = window;
  }

  std::vector<cv::Mat> xy;
  cv::split(out.g, xy);
  cv::Mat mag;
  cv::magnitude(xy[0], xy[1], mag);
  std::vector<float> m(mag.begin<float>(), mag.end<float>());
  const double q = std::clamp(options.saturation_quantile, 0.0, 1.0);
  const std::size_t k = std::min(m.size() - 1, static_cast<std::size_t>(q * static_cast<double>(m.size() - 1)));
  std::nth_element(m.begin(), m.begin() + static_cast<std::ptrdiff_t>(k), m.end());
  // A floor keeps a flat (featureless) image from turning noise into full scores.
  out.saturation = std::max(static_cast<double>(m[k]), 0.5);
  return out;
}

Eigen::Vector2d sample_gradient(const GradientImage& image, const Eigen::Vector2d& pixel) {
  if (!(pixel.x() >= 0 && pixel.y() >= 0 && pixel.x() <= image.width - 1 && pixel.y() <= image.height - 1))
    return Eigen::Vector2d::Zero();
  if (!image.g_fine.empty()) {
    const double u = (pixel.x() - image.window.x + 0.5) * image.scale - 0.5;
    const double v = (pixel.y() - image.window.y + 0.5) * image.scale - 0.5;
    if (u >= 0 && v >= 0 && u <= image.g_fine.cols - 1 && v <= image.g_fine.rows - 1) return bilinear(image.g_fine, u, v);
  }
  return bilinear(image.g, pixel.x(), pixel.y());
}

namespace {

void check_size(const cv::Mat& image, const Pinhole& k, const std::string& what) {
  if (!image.empty() && (image.cols != k.width || image.rows != k.height))
    throw InputError("<match>", what,
                     "image is " + std::to_string(image.cols) + "x" + std::to_string(image.rows) +
                         " but the sensor is " + std::to_string(k.width) + "x" + std::to_string(k.height));
}

}  // namespace

namespace {

// The options a gradient image depends on are the same (the FLIR's blur resolved).
bool same_gradient(const OpticalTermOptions& a, const OpticalTermOptions& b) {
  return a.blur_px == b.blur_px && a.gradient_upsample == b.gradient_upsample &&
         a.fine_window_margin_m == b.fine_window_margin_m &&
         a.saturation_quantile == b.saturation_quantile;
}
OpticalTermOptions flir_gradient_options(const OpticalTermOptions& o) {
  OpticalTermOptions f = o;
  if (f.flir_blur_px >= 0) f.blur_px = f.flir_blur_px;
  return f;
}

// Where the object can appear in sensor i's image during a search from h: its
// bounding sphere (radius r) at h's pose, seen from as near as the search's depth box
// allows (6 m nearer), grown by margin_m across and 12 px (the FLIR offset box is
// 8 px). Empty (= the whole image) when the object's centre is not in front of the sensor.
cv::Rect object_window(const Hypothesis& h, std::size_t i, const Model& model, double margin_m) {
  const Pinhole& k = h.rig.sensor(i).pinhole();
  const Eigen::Vector3d centre = h.rig.sensor_from_world(i) * (h.world_from_model * (model.bbox_min() + 0.5 * model.size()));
  const std::optional<Eigen::Vector2d> p = project(k, centre);
  if (!p || !(centre.z() > 1.0)) return {};
  const double r = 0.5 * model.size().norm();
  const double z_near = std::max(1.0, centre.z() - r - 6.0);
  const double hu = (1.15 * r + margin_m) * k.su / z_near + 12, hv = (1.15 * r + margin_m) * k.sv / z_near + 12;
  const int u0 = static_cast<int>(std::floor(p->x() - hu)), v0 = static_cast<int>(std::floor(p->y() - hv));
  return {u0, v0, static_cast<int>(std::ceil(2 * hu)) + 1, static_cast<int>(std::ceil(2 * hv)) + 1};
}

}  // namespace

namespace {
// Whether two option sets give the same scene points (the share may differ).
bool same_scene_points(const FlirSceneOptions& a, const FlirSceneOptions& b) {
  return a.window_boxes == b.window_boxes && a.feature_quantile == b.feature_quantile && a.max_features == b.max_features &&
         a.max_depth_spread == b.max_depth_spread && a.blur_px == b.blur_px && a.min_features == b.min_features;
}
bool same_scene_points(const LadarSceneOptions& a, const LadarSceneOptions& b) {
  return a.window_boxes == b.window_boxes && a.min_jump_m == b.min_jump_m && a.min_jump_fraction == b.min_jump_fraction &&
         a.jump_ratio == b.jump_ratio && a.max_features == b.max_features && a.blur_px == b.blur_px &&
         a.min_features == b.min_features;
}
}  // namespace

// Lent, not bound to a thread: a thread waiting inside the cast's parallel loop may
// start another evaluation, which then takes a workspace of its own.
struct MatchError::WorkspacePool {
  struct Workspace {
    PredictionWorkspace prediction;
    SampledSurface surface;   // the range term's samples
    PredictedEdges edges;     // an optical term's edges
  };
  class Lease {
   public:
    explicit Lease(WorkspacePool& pool) : pool_(pool) {
      const std::lock_guard<std::mutex> lock(pool_.mutex);
      if (pool_.idle.empty()) {
        workspace_ = std::make_unique<Workspace>();
      } else {
        workspace_ = std::move(pool_.idle.back());
        pool_.idle.pop_back();
      }
    }
    ~Lease() {
      const std::lock_guard<std::mutex> lock(pool_.mutex);
      pool_.idle.push_back(std::move(workspace_));
    }
    Lease(const Lease&) = delete;
    Lease& operator=(const Lease&) = delete;
    Workspace& get() const { return *workspace_; }

   private:
    WorkspacePool& pool_;
    std::unique_ptr<Workspace> workspace_;
  };
  std::mutex mutex;
  std::vector<std::unique_ptr<Workspace>> idle;
};

MatchError::MatchError(const FeaturePredictor& predictor, Hypothesis start, const MatchData& data,
                       MatchErrorOptions options, const MatchError* gradients_from)
    : predictor_(&predictor), start_(std::move(start)), options_(options),
      workspaces_(gradients_from ? gradients_from->workspaces_ : std::make_shared<WorkspacePool>()) {
  const MatchWeights& w = options_.weights;
  // Occluders in the world need each pose's own visibility (features.h).
  if (options_.optical.visibility_cell_px > 0 && !predictor.has_occluders()) {
    const Eigen::Vector3d light_in_model =
        start_.world_from_model.rotation.conjugate() * options_.edges.light_in_world.normalized();
    const double cell_px = options_.optical.visibility_cell_px;
    if (gradients_from && gradients_from->visibility_ &&
        gradients_from->visibility_->serves(predictor, options_.edges, light_in_model, cell_px))
      visibility_ = gradients_from->visibility_;
    else
      visibility_ = std::make_shared<const VisibilityCache>(predictor, options_.edges, light_in_model, cell_px);
  }
  if (start_.color && !data.color.empty() && w.color > 0) {
    check_size(data.color, start_.rig.sensor(*start_.color).pinhole(), "color");
    if (gradients_from && !gradients_from->color_grad_.empty() &&
        same_gradient(gradients_from->options_.optical, options_.optical))
      color_grad_ = gradients_from->color_grad_;
    else
      color_grad_ = make_gradient_image(data.color, options_.optical,
                                        object_window(start_, *start_.color, predictor.model(), options_.optical.fine_window_margin_m));
    use_color_ = true;
  }
  if (start_.thermal && !data.thermal.empty() && w.flir > 0) {
    check_size(data.thermal, start_.rig.sensor(*start_.thermal).pinhole(), "thermal");
    const OpticalTermOptions fo = flir_gradient_options(options_.optical);
    if (gradients_from && !gradients_from->flir_grad_.empty() &&
        same_gradient(flir_gradient_options(gradients_from->options_.optical), fo))
      flir_grad_ = gradients_from->flir_grad_;
    else
      flir_grad_ = make_gradient_image(data.thermal, fo,
                                       object_window(start_, *start_.thermal, predictor.model(), fo.fine_window_margin_m));
    use_flir_ = true;
    const FlirSceneOptions& so = options_.flir_scene;
    if (so.share > 0) {
      if (gradients_from && gradients_from->flir_scene_ && same_scene_points(gradients_from->options_.flir_scene, so))
        flir_scene_ = gradients_from->flir_scene_;
      else
        flir_scene_ = std::make_shared<const std::vector<FlirScenePoint>>(flir_scene_points(
            start_, MatchParams{}, data, predictor.model().bbox_min(), predictor.model().bbox_min() + predictor.model().size(), so));
      scene_cache_ = std::make_shared<SceneErrorCache>();
    }
  }
  if (start_.range && data.range && w.range > 0) {
    const Pinhole& k = start_.rig.sensor(*start_.range).pinhole();
    if (data.range->width != k.width || data.range->height != k.height ||
        data.range->range_m.size() != static_cast<std::size_t>(k.width) * static_cast<std::size_t>(k.height))
      throw InputError("<match>", "range", "range image size differs from the range sensor's");
    range_ = data.range;
    use_range_ = true;
    const LadarSceneOptions& so = options_.ladar_scene;
    if (so.share > 0 && start_.color && !data.color.empty()) {
      if (gradients_from && gradients_from->ladar_scene_ && same_scene_points(gradients_from->options_.ladar_scene, so) &&
          gradients_from->options_.range.footprint_samples == options_.range.footprint_samples) {
        ladar_scene_ = gradients_from->ladar_scene_;
        ladar_scene_grad_ = gradients_from->ladar_scene_grad_;
      } else {
        ladar_scene_ = std::make_shared<const std::vector<LadarScenePoint>>(
            ladar_scene_points(start_, MatchParams{}, data, predictor.model().bbox_min(),
                               predictor.model().bbox_min() + predictor.model().size(), so, options_.range.footprint_samples));
        if (!ladar_scene_->empty()) {
          OpticalTermOptions go;
          go.gradient_upsample = 1;
          go.blur_px = so.blur_px;
          ladar_scene_grad_ = std::make_shared<const GradientImage>(make_gradient_image(data.color, go));
        }
      }
      ladar_scene_cache_ = std::make_shared<SceneErrorCache>();
    }
  }
}

double MatchError::range_term(const Rig& rig, ErrorTerms& counts, std::vector<MatchedRangePixel>* details) const {
  const RangeTermOptions& o = options_.range;
  const Pinhole& k = rig.sensor(*start_.range).pinhole();
  const int n = std::max(1, o.footprint_samples);
  const Pinhole fine = finer_pinhole(k, n);  // n x n footprint rays per LADAR pixel
  // A workspace kept across evaluations: it holds the footprint rays of the whole LADAR
  // image (n^2 per pixel), which depend on the sensor alone. Made anew per call they
  // took 40% of an evaluation.
  const WorkspacePool::Lease lease(*workspaces_);
  SampledSurface& s = lease.get().surface;
  predictor_->sample_surface(fine, rig.sensor_from_world(*start_.range), start_.world_from_model, {},
                             lease.get().prediction, s);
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
  // The ground the object rests on (below), in the sensor frame: n . x = plane.
  const Rigid3 sensor_from_model = rig.sensor_from_world(*start_.range) * start_.world_from_model;
  const Eigen::Vector3d normal = sensor_from_model.rotate(Eigen::Vector3d::UnitY());
  const Eigen::Vector3d centre = sensor_from_model * Eigen::Vector3d(0, predictor_->model().bbox_min().y(), 0);
  const double plane = normal.dot(centre);
  const bool undistorted = fine.distortion.is_zero();  // then the ray is pixel_to_ray's, inline
  const auto footprint_ray = [&](int u, int v, int a, int b) {
    return undistorted ? Eigen::Vector3d((u * n + b - fine.tu) / fine.su, (v * n + a - fine.tv) / fine.sv, 1.0).normalized()
                       : pixel_to_ray(fine, Eigen::Vector2d(u * n + b, v * n + a));
  };
  if (o.ground_plane) {
    // The ground the object rests on: the plane y = bbox_min.y of the model frame (its
    // lowest point; the frame moves with the hypothesis, so pitch and roll tilt it). A
    // footprint ray under the object's lower edge returns from the ground in front of
    // it, nearer than the object: the first pulse there is ground, not object. Without
    // it the object's bottom LADAR row scored "data in front" (cost >= occluded_cost)
    // at the truth, and the search rolled and slid the object by ~1.5 LADAR px to shed
    // that row.
    // Only ground near the object (its footprint radius x 3) stands in for the terrain.
    const Eigen::Vector3d sz = predictor_->model().size();
    const double near2 = std::pow(1.5 * std::hypot(sz.x(), sz.z()), 2);
    for (int v = vmin; v <= vmax; ++v)
      for (int u = umin; u <= umax; ++u) {
        float& m = model[static_cast<std::size_t>(v) * w + u];
        if (!std::isfinite(m)) continue;
        for (int a = 0; a < n; ++a)
          for (int b = 0; b < n; ++b) {
            const Eigen::Vector3d d = footprint_ray(u, v, a, b);
            const double nd = normal.dot(d);
            if (std::abs(nd) < 1e-12) continue;
            const double t = plane / nd;
            if (!(t > 0) || t >= m) continue;
            if ((t * d - centre).squaredNorm() > near2) continue;
            m = static_cast<float>(t);
          }
      }
  }
  // Is the return at range d, in front of the model's hit at range m, the ground the
  // object stands on (RangeTermOptions::ground_band_m)?
  const bool use_ground_band = o.ground_plane && o.ground_band_m > 0;
  const auto on_ground = [&](int u, int v, double m, double d) {
    const double centre_height = normal.dot(footprint_ray(u, v, n / 2, n / 2)) * m - plane;
    if (centre_height > o.ground_band_object_m) return false;
    for (int a = 0; a < n; ++a)
      for (int b = 0; b < n; ++b)
        if (std::abs(normal.dot(footprint_ray(u, v, a, b)) * d - plane) <= o.ground_band_m) return true;
    return false;
  };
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
          if (use_ground_band && kind == RangeMatchKind::occluded && c > o.ground_band_cost && on_ground(u, v, m, d))
            c = o.ground_band_cost, kind = RangeMatchKind::ground;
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

void MatchError::predicted_edges(std::size_t sensor, const Rig& rig, PredictionWorkspace& workspace,
                                 PredictedEdges& out) const {
  const RigSensor& rs = rig.sensor(sensor);
  const Rigid3 sensor_from_world = rig.sensor_from_world(sensor);
  if (!visibility_) {
    predictor_->predict_edges(rs.pinhole(), sensor_from_world, start_.world_from_model, options_.edges, workspace, out);
    return;
  }
  const Eigen::Vector3d centre_in_model = (sensor_from_world * start_.world_from_model).inverse().translation;
  // The start's focal length, not this rig's: the colour scale parameters change su
  // and sv by tenths of a percent, and the cells must not move with them.
  const Pinhole& k0 = start_.rig.sensor(sensor).pinhole();
  const double focal_px = std::max(k0.su, k0.sv);
  const auto runs = visibility_->runs(static_cast<int>(sensor), centre_in_model, focal_px, workspace);
  predictor_->project_runs(*runs, rs.pinhole(), sensor_from_world, start_.world_from_model, out);
}

double MatchError::optical_term(const GradientImage& image, std::size_t sensor, const Rig& rig, bool internal_edges,
                                int& samples, int& edge_count, std::vector<MatchedEdge>* details,
                                double polarity, double signed_share) const {
  const OpticalTermOptions& o = options_.optical;
  const WorkspacePool::Lease lease(*workspaces_);
  PredictedEdges& pe = lease.get().edges;
  predicted_edges(sensor, rig, lease.get().prediction, pe);
  const double inv_sat = 1.0 / image.saturation;
  const double spacing = std::max(0.25, o.sample_spacing_px);
  double score = 0, weight_sum = 0;
  samples = 0;
  edge_count = 0;
  for (const PredictedEdge& e : pe.edges) {
    if (!internal_edges && e.kind == EdgeKind::internal) continue;
    const double weight = e.kind == EdgeKind::internal ? o.internal_edge_weight : 1.0;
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
      const bool unsigned_score = polarity == 0 || e.kind == EdgeKind::internal;
      const double across = unsigned_score
                                ? std::abs(gn)
                                : std::max(0.0, -polarity * gn) + o.flir_reverse_weight * std::max(0.0, polarity * gn);
      const double along_penalty = o.tangential_weight * std::abs(g.x() * nrm.y() - g.y() * nrm.x());
      double s = std::tanh(std::max(0.0, across - along_penalty) * inv_sat);
      if (unsigned_score && signed_share > 0 && e.kind != EdgeKind::internal)  // part of it hot-object signed
        s = (1 - signed_share) * s + signed_share * std::tanh(std::max(0.0, -gn - along_penalty) * inv_sat);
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
    score += weight * edge_score;
    weight_sum += weight * edge_samples;
    samples += edge_samples;
    if (details && edge_samples > 0) {
      std::nth_element(offsets.begin(), offsets.begin() + static_cast<std::ptrdiff_t>(offsets.size() / 2), offsets.end());
      const double off = offsets[offsets.size() / 2];
      details->push_back({e.edge, e.kind, e.a_pixel, e.b_pixel, e.a_pixel + off * nrm, e.b_pixel + off * nrm,
                          edge_score / edge_samples});
    }
  }
  return weight_sum > 0 ? 1.0 - score / weight_sum : 1.0;
}

struct MatchError::SceneErrorCache {
  using Key = std::array<double, 7>;
  std::mutex mutex;
  std::array<std::pair<Key, double>, 32> entries{};
  std::size_t size = 0, next = 0;
};

namespace {

// The cached value of a scene part for the sensor-to-sensor transform `key_from` (one
// computed by `compute` when not cached). The transform comes from the mountings alone
// (sensor/rig.h), so the same offsets give the same bits whatever the pose, and the
// cache compares keys exactly (no rounding: deterministic).
template <class Cache, class Compute>
double cached_scene_error(Cache& c, const Rigid3& key_from, const Compute& compute) {
  const Eigen::Quaterniond& q = key_from.rotation;
  const Eigen::Vector3d& t = key_from.translation;
  const typename Cache::Key key = {q.w(), q.x(), q.y(), q.z(), t.x(), t.y(), t.z()};
  {
    const std::lock_guard<std::mutex> lock(c.mutex);
    for (std::size_t i = 0; i < c.size; ++i)
      if (c.entries[i].first == key) return c.entries[i].second;
  }
  const double e = compute();
  const std::lock_guard<std::mutex> lock(c.mutex);
  c.entries[c.next] = {key, e};
  c.next = (c.next + 1) % c.entries.size();
  c.size = std::min(c.size + 1, c.entries.size());
  return e;
}

}  // namespace

double MatchError::scene_error(const Rig& rig) const {
  const Rigid3 flir_from_colour = rig.sensor_from_sensor(*start_.thermal, *start_.color);
  return cached_scene_error(*scene_cache_, flir_from_colour, [&] {
    return flir_scene_error(*flir_scene_, flir_grad_, rig.sensor(*start_.thermal).pinhole(), flir_from_colour);
  });
}

double MatchError::ladar_scene_error_at(const Rig& rig) const {
  const Rigid3 colour_from_ladar = rig.sensor_from_sensor(*start_.color, *start_.range);
  return cached_scene_error(*ladar_scene_cache_, colour_from_ladar, [&] {
    return ladar_scene_error(*ladar_scene_, *ladar_scene_grad_, rig.sensor(*start_.color).pinhole(), colour_from_ladar);
  });
}

ErrorTerms MatchError::evaluate_rig(const Rig& rig, MatchDetails* details) const {
  ErrorTerms t;
  const MatchWeights& w = options_.weights;
  double sum = 0, wsum = 0;
  if (use_range_) {
    t.range = range_term(rig, t, details ? &details->range : nullptr);
    if (ladar_scene_ && !ladar_scene_->empty()) {
      const double share = options_.ladar_scene.share;
      t.range = (1 - share) * t.range + share * ladar_scene_error_at(rig);
    }
    sum += w.range * t.range, wsum += w.range;
  }
  if (use_color_) {
    t.color = optical_term(color_grad_, *start_.color, rig, options_.optical.color_internal_edges, t.color_samples, t.color_edges,
                           details ? &details->color : nullptr);
    sum += w.color * t.color, wsum += w.color;
  }
  if (use_flir_) {
    t.flir = optical_term(flir_grad_, *start_.thermal, rig, options_.optical.flir_internal_edges, t.flir_samples, t.flir_edges,
                          details ? &details->flir : nullptr, options_.optical.flir_polarity,
                          options_.optical.flir_signed_share);
    if (flir_scene_ && !flir_scene_->empty()) {
      const double share = options_.flir_scene.share;
      t.flir = (1 - share) * t.flir + share * scene_error(rig);
    }
    sum += w.flir * t.flir, wsum += w.flir;
  }
  t.total = wsum > 0 ? sum / wsum : 1.0;
  return t;
}

ErrorTerms MatchError::evaluate(const MatchParams& p, MatchDetails* details) const {
  return evaluate_rig(start_.rig_at(p), details);
}

}  // namespace mv
