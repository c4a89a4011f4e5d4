#include "match/trace.h"

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <random>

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
  for (RangeMatchKind k : {RangeMatchKind::fit, RangeMatchKind::omission, RangeMatchKind::occluded, RangeMatchKind::unexplained})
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

TraceStep trace_step_from_json(const std::string& line, const std::string& file, int line_number) {
  try {
    const json j = json::parse(line);
    TraceStep s;
    s.step = j.at("step").get<int>();
    s.phase = j.at("phase").get<std::string>();
    s.evaluations = j.at("evaluations").get<int>();
    s.params = params_from(j.at("params"));
    s.steps = params_from(j.at("steps"));
    const json& q = j.at("platform_from_world").at("q_wxyz");
    const json& t = j.at("platform_from_world").at("t_m");
    s.platform_from_world = Rigid3(Eigen::Quaterniond(q.at(0).get<double>(), q.at(1).get<double>(), q.at(2).get<double>(),
                                                      q.at(3).get<double>()),
                                   Eigen::Vector3d(t.at(0).get<double>(), t.at(1).get<double>(), t.at(2).get<double>()));
    if (!s.platform_from_world.is_finite()) throw std::invalid_argument("platform_from_world is not finite");
    s.flir_offset_m = vec2_from(j.at("flir_offset_m"));
    s.ladar_offset_m = vec2_from(j.at("ladar_offset_m"));
    s.offsets_px.flir = vec2_from(j.at("offsets_px").at("flir"));
    s.offsets_px.ladar = vec2_from(j.at("offsets_px").at("ladar"));
    s.color_su = j.at("color_su").get<double>();
    s.color_sv = j.at("color_sv").get<double>();
    const json& e = j.at("terms");
    s.terms.range = get_num(e.at("range"));
    s.terms.color = get_num(e.at("color"));
    s.terms.flir = get_num(e.at("flir"));
    s.terms.total = e.at("total").get<double>();
    s.terms.range_pixels = e.at("range_pixels").get<int>();
    s.terms.range_unexplained = e.at("range_unexplained").get<int>();
    s.terms.color_samples = e.at("color_samples").get<int>();
    s.terms.flir_samples = e.at("flir_samples").get<int>();
    const json& m = j.at("matched");
    s.matched.color = edges_from(m.at("color"));
    s.matched.flir = edges_from(m.at("flir"));
    for (const json& r : m.at("range"))
      s.matched.range.push_back({r.at("u").get<int>(), r.at("v").get<int>(), get_num(r.at("model_m")),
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
  // A unique temporary beside the target, so the final rename stays on one file system.
  std::random_device rd;
  tmp_ = path_ + ".tmp" + std::to_string(rd());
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
    c->sensor.intrinsics.su = step.color_su;
    c->sensor.intrinsics.sv = step.color_sv;
  }
  (void)out.rig();  // validates the result (throws InputError naming the scene)
  return out;
}

}  // namespace mv
