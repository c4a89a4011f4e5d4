#include "geometry/sensor_model.h"

#include <cmath>
#include <numbers>

#include "geometry/error.h"
#include "geometry/text_words.h"

namespace mv {
const char* model_name(const SensorModel& model) {
  return std::visit(Overloaded{[](const Pinhole&) { return "pinhole"; }, [](const SpinningLidar&) { return "spinning_lidar"; },
                               [](const UnorderedPoints&) { return "unordered_points"; }},
                    model);
}

void validate(const SensorModel& model, const std::string& file, const std::string& key) {
  const auto checked = [&](const auto& m) {
    try {
      m.validate();
    } catch (const InputError& e) {
      throw InputError(file, key + "." + e.key(), e.problem());
    }
  };
  std::visit(Overloaded{[&](const Pinhole& k) { validate(k, file, key); }, [&](const SpinningLidar& l) { checked(l); },
                        [&](const UnorderedPoints& u) { checked(u); }},
             model);
}

Eigen::Vector2i image_size(const SensorModel& model) {
  return std::visit(Overloaded{[](const Pinhole& k) { return Eigen::Vector2i(k.width, k.height); },
                               [](const SpinningLidar& l) { return Eigen::Vector2i(l.cols(), l.rows()); },
                               [](const UnorderedPoints& u) { return Eigen::Vector2i(u.cols(), u.rows()); }},
                    model);
}

std::optional<Eigen::Vector2d> project(const SensorModel& model, const Eigen::Vector3d& p) {
  return std::visit(Overloaded{[&](const Pinhole& k) { return project(k, p); },
                               [&](const SpinningLidar& l) -> std::optional<Eigen::Vector2d> {
                                 const auto cell = l.cell_of(p);
                                 if (!cell) return std::nullopt;
                                 // The column's fraction from the azimuth itself, not the
                                 // cell: points between two columns project between them.
                                 const double azimuth = std::atan2(p.y(), p.x());
                                 double steps = (l.clockwise ? l.azimuth_start_rad - azimuth
                                                             : azimuth - l.azimuth_start_rad) /
                                                l.azimuth_step_rad;
                                 const double turn = 2 * std::numbers::pi / l.azimuth_step_rad;
                                 steps -= turn * std::round((steps - cell->col) / turn);
                                 return Eigen::Vector2d(steps, cell->row);
                               },
                               [&](const UnorderedPoints& u) { return u.project(p); }},
                    model);
}

Eigen::Vector3d pixel_ray(const SensorModel& model, const Eigen::Vector2d& pixel) {
  return std::visit(Overloaded{[&](const Pinhole& k) { return pixel_to_ray(k, pixel); },
                               [&](const SpinningLidar& l) { return l.ray(pixel.y(), pixel.x()); },
                               [&](const UnorderedPoints& u) { return u.ray(pixel); }},
                    model);
}

Eigen::Vector3d back_project(const SensorModel& model, const Eigen::Vector2d& pixel, double range_m) {
  return range_m * pixel_ray(model, pixel);
}

double footprint_m(const SensorModel& model, double range_m) {
  return std::visit(Overloaded{[&](const Pinhole& k) { return range_m / k.su; },
                               [&](const SpinningLidar& l) { return range_m * l.azimuth_step_rad; },
                               [&](const UnorderedPoints& u) { return range_m * u.resolution_rad; }},
                    model);
}

}  // namespace mv
