#include "match/trace.h"

#include <cmath>
#include <cstdint>
#include <limits>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "geometry/error.h"
#include "geometry/file_io.h"

namespace mv {

using nlohmann::json;

namespace {

json num(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }
double get_num(const json& j) { return j.is_number() ? j.get<double>() : std::numeric_limits<double>::quiet_NaN(); }

json params_json(const MatchParams& p) {
  json j = json::object();
  for (int i = 0; i < kMatchParamCount; ++i) j[match_param_name(i)] = p[i];
  return j;
}
MatchParams params_from(const json& j) {
  MatchParams p{};
  for (int i = 0; i < kMatchParamCount; ++i) p[i] = j.at(match_param_name(i)).get<double>();
  return p;
}
json vec2(const Eigen::Vector2d& v) { return json::array({num(v.x()), num(v.y())}); }
Eigen::Vector2d vec2_from(const json& j) {
  if (j.is_null()) return Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN());
  return {get_num(j.at(0)), get_num(j.at(1))};
}
json seg(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return json::array({a.x(), a.y(), b.x(), b.y()}); }

json edges_json(const std::vector<MatchedEdge>& edges) {
  json a = json::array();
  for (const MatchedEdge& e : edges)
    a.push_back({{"edge", e.edge},
                 {"kind", e.kind == EdgeKind::silhouette ? "silhouette" : "internal"},
                 {"model", seg(e.model_a, e.model_b)},
                 {"data", seg(e.data_a, e.data_b)},
                 {"score", e.score}});
  return a;
}
std::vector<MatchedEdge> edges_from(const json& a) {
  std::vector<MatchedEdge> out;
  for (const json& j : a) {
    MatchedEdge e;
    e.edge = j.at("edge").get<int>();
    e.kind = j.at("kind").get<std::string>() == "internal" ? EdgeKind::internal : EdgeKind::silhouette;
    const json& m = j.at("model");
    const json& d = j.at("data");
    e.model_a = {m.at(0).get<double>(), m.at(1).get<double>()};
    e.model_b = {m.at(2).get<double>(), m.at(3).get<double>()};
    e.data_a = {d.at(0).get<double>(), d.at(1).get<double>()};
    e.data_b = {d.at(2).get<double>(), d.at(3).get<double>()};
    e.score = j.at("score").get<double>();
    out.push_back(e);
  }
  return out;
}

RangeMatchKind range_kind_from(const std::string& s) {
  for (RangeMatchKind k : {RangeMatchKind::fit, RangeMatchKind::omission, RangeMatchKind::occluded, RangeMatchKind::unexplained,
                           RangeMatchKind::ground})
    if (s == to_string(k)) return k;
  throw std::invalid_argument("unknown range match kind '" + s + "'");
}

}  // namespace

std::string trace_step_to_json(const TraceStep& s) {
  const Eigen::Quaterniond& q = s.platform_from_world.rotation;
  const Eigen::Vector3d& t = s.platform_from_world.translation;
  json range = json::array();
  for (const MatchedRangePixel& r : s.matched.range)
    range.push_back({{"u", r.u}, {"v", r.v}, {"model_m", num(r.model_range_m)}, {"data_m", num(r.data_range_m)},
                     {"kind", to_string(r.kind)}, {"cost", r.cost}});
  const bool has_flir = std::isfinite(s.offsets_px.flir.x()), has_ladar = std::isfinite(s.offsets_px.ladar.x());
  json j = {
      {"step", s.step},
      {"phase", s.phase},
      {"evaluations", s.evaluations},
      {"params", params_json(s.params)},
      {"steps", params_json(s.steps)},
      {"platform_from_world", {{"q_wxyz", {q.w(), q.x(), q.y(), q.z()}}, {"t_m", {t.x(), t.y(), t.z()}}}},
      {"flir_offset_m", vec2(s.flir_offset_m)},
      {"ladar_offset_m", vec2(s.ladar_offset_m)},
      {"offsets_px", {{"flir", has_flir ? vec2(s.offsets_px.flir) : json(nullptr)},
                      {"ladar", has_ladar ? vec2(s.offsets_px.ladar) : json(nullptr)}}},
      {"color_su", s.color_su},
      {"color_sv", s.color_sv},
      {"terms", {{"range", num(s.terms.range)},
                 {"color", num(s.terms.color)},
                 {"flir", num(s.terms.flir)},
                 {"total", s.terms.total},
                 {"range_pixels", s.terms.range_pixels},
                 {"range_unexplained", s.terms.range_unexplained},
                 {"color_samples", s.terms.color_samples},
                 {"flir_samples", s.terms.flir_samples}}},
      {"matched", {{"color", edges_json(s.matched.color)}, {"flir", edges_json(s.matched.flir)}, {"range", range}}}};
  return j.dump();
}

namespace {

// A count or index: a JSON integer (not 1.5, not 1e3) within [minimum, INT_MAX].
int whole_number(const json& j, const char* key, int minimum = 0) {
  if (!j.is_number_integer()) throw std::invalid_argument(std::string(key) + " must be a whole number, got " + j.dump());
  const auto v = j.is_number_unsigned() ? static_cast<long double>(j.get<std::uint64_t>()) : j.get<std::int64_t>();
  if (v < minimum || v > std::numeric_limits<int>::max())
    throw std::invalid_argument(std::string(key) + " is out of range: " + j.dump());
  return static_cast<int>(v);
}

// A metres offset: null (absent) or two finite numbers within the pose limit.
Eigen::Vector2d offset_from(const json& j, const char* key) {
  const Eigen::Vector2d v = vec2_from(j);
  if (j.is_null()) return v;
  if (!v.allFinite() || v.cwiseAbs().maxCoeff() > kMaxPoseTranslationM)
    throw std::invalid_argument(std::string(key) + " must be two finite numbers within " +
                                std::to_string(int(kMaxPoseTranslationM)) + " m, got " + j.dump());
  return v;
}

double scale_from(const json& j, const char* key) {
  const double v = j.get<double>();
  if (!std::isfinite(v) || v < 0 || v > 1e6) throw std::invalid_argument(std::string(key) + " must be in [0, 1e6] px, got " + j.dump());
  return v;
}

}  // namespace

TraceStep trace_step_from_json(const std::string& line, const std::string& file, int line_number) {
  try {
    const json j = json::parse(line);
    TraceStep s;
    s.step = whole_number(j.at("step"), "step");
    s.phase = j.at("phase").get<std::string>();
    s.evaluations = whole_number(j.at("evaluations"), "evaluations");
    s.params = params_from(j.at("params"));
    s.steps = params_from(j.at("steps"));
    const json& q = j.at("platform_from_world").at("q_wxyz");
    const json& t = j.at("platform_from_world").at("t_m");
    if (q.size() != 4 || t.size() != 3) throw std::invalid_argument("platform_from_world needs q_wxyz[4] and t_m[3]");
    const Eigen::Quaterniond quat(q.at(0).get<double>(), q.at(1).get<double>(), q.at(2).get<double>(), q.at(3).get<double>());
    // Written normalised; a zero or far-from-unit quaternion is not a rotation.
    if (!(std::abs(quat.norm() - 1.0) <= 1e-3))
      throw std::invalid_argument("platform_from_world.q_wxyz must be a unit quaternion, its norm is " + std::to_string(quat.norm()));
    s.platform_from_world =
        Rigid3(quat, Eigen::Vector3d(t.at(0).get<double>(), t.at(1).get<double>(), t.at(2).get<double>()));
    if (const auto problem = pose_problem(s.platform_from_world))
      throw std::invalid_argument("platform_from_world: " + *problem);
    s.flir_offset_m = offset_from(j.at("flir_offset_m"), "flir_offset_m");
    s.ladar_offset_m = offset_from(j.at("ladar_offset_m"), "ladar_offset_m");
    s.offsets_px.flir = vec2_from(j.at("offsets_px").at("flir"));
    s.offsets_px.ladar = vec2_from(j.at("offsets_px").at("ladar"));
    s.color_su = scale_from(j.at("color_su"), "color_su");
    s.color_sv = scale_from(j.at("color_sv"), "color_sv");
    const json& e = j.at("terms");
    s.terms.range = get_num(e.at("range"));
    s.terms.color = get_num(e.at("color"));
    s.terms.flir = get_num(e.at("flir"));
    s.terms.total = e.at("total").get<double>();
    s.terms.range_pixels = whole_number(e.at("range_pixels"), "range_pixels");
    s.terms.range_unexplained = whole_number(e.at("range_unexplained"), "range_unexplained");
    s.terms.color_samples = whole_number(e.at("color_samples"), "color_samples");
    s.terms.flir_samples = whole_number(e.at("flir_samples"), "flir_samples");
    const json& m = j.at("matched");
    s.matched.color = edges_from(m.at("color"));
    s.matched.flir = edges_from(m.at("flir"));
    for (const json& r : m.at("range"))
      s.matched.range.push_back({whole_number(r.at("u"), "u"), whole_number(r.at("v"), "v"), get_num(r.at("model_m")),
                                 get_num(r.at("data_m")), range_kind_from(r.at("kind").get<std::string>()),
                                 r.at("cost").get<double>()});
    return s;
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& ex) {
    throw InputError(file, "line " + std::to_string(line_number), std::string("bad trace step: ") + ex.what());
  }
}

TraceWriter::TraceWriter(std::string path) : path_(std::move(path)) {
  // A temporary beside the target, so the final rename stays on one file system;
  // ones left by killed runs are removed first.
  require_replaceable(path_);
  remove_stale_temporaries(path_);
  tmp_ = temporary_name(path_);
  out_.open(tmp_, std::ios::out | std::ios::trunc);
  if (!out_) throw InputError(path_, "cannot write the trace file (is the folder there?)");
}

TraceWriter::~TraceWriter() {
  if (!closed_) {
    out_.close();
    std::error_code ec;
    std::filesystem::remove(tmp_, ec);
  }
}

void TraceWriter::write(const TraceStep& step) {
  if (closed_) throw InputError(path_, "trace already closed");
  out_ << trace_step_to_json(step) << '\n';
  if (!out_) throw InputError(path_, "writing the trace failed");
  ++lines_;
}

TraceSink TraceWriter::sink() {
  return [this](const TraceStep& s) { write(s); };
}

void TraceWriter::close() {
  if (closed_) return;
  out_.close();
  closed_ = true;
  std::error_code ec;
  std::filesystem::rename(tmp_, path_, ec);
  if (ec) {
    std::filesystem::remove(tmp_, ec);
    throw InputError(path_, "cannot move the trace into place");
  }
}

std::vector<TraceStep> load_trace(const std::string& path) {
  const std::string text = read_file(path);
  std::vector<TraceStep> out;
  std::size_t pos = 0;
  int line = 0;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    ++line;
    const std::string l = text.substr(pos, end - pos);
    if (l.find_first_not_of(" \t\r") != std::string::npos) out.push_back(trace_step_from_json(l, path, line));
    pos = end + 1;
  }
  if (out.empty()) throw InputError(path, "the trace has no steps");
  return out;
}

Scene scene_at_trace_step(const Scene& scene, const TraceStep& step) {
  Scene out = scene;
  out.platform_from_world = step.platform_from_world;
  auto first = [&](SensorKind k) -> SensorEntry* {
    for (SensorEntry& s : out.sensors)
      if (s.sensor.kind == k) return &s;
    return nullptr;
  };
  if (SensorEntry* f = first(SensorKind::thermal); f && std::isfinite(step.flir_offset_m.x()))
    f->sensor.sensor_from_platform.translation.head<2>() = step.flir_offset_m;
  if (SensorEntry* l = first(SensorKind::range); l && std::isfinite(step.ladar_offset_m.x()))
    l->sensor.sensor_from_platform.translation.head<2>() = step.ladar_offset_m;
  if (SensorEntry* c = first(SensorKind::color); c && step.color_su > 0 && step.color_sv > 0) {
    c->sensor.pinhole().su = step.color_su;
    c->sensor.pinhole().sv = step.color_sv;
  }
  (void)out.rig();  // validates the result (throws InputError naming the scene)
  return out;
}

}  // namespace mv
