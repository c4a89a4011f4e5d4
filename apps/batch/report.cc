#include "apps/batch/report.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <map>
#include <memory>
#include <sstream>

#include "apps/batch/plots.h"
#include "geometry/error.h"
#include "geometry/file_io.h"
#include "gl/renderer.h"
#include "view/scene_views.h"

namespace mv::batch {
namespace {

using json = nlohmann::json;
namespace fs = std::filesystem;

// One judged item: a match fit, or a true vehicle of a recognize frame.
struct Item {
  std::size_t frame = 0;
  std::string id, model, verdict, named;
  bool ok = false;      // success (match) or named right (recognize)
  bool detected = false;
  double range_m = NAN, time_hours = NAN;
  std::map<std::string, double> errors, sigma;
};

struct Tally {
  std::vector<Item> items;
  std::vector<std::pair<std::string, std::string>> failed;  // id, error
  std::size_t frames = 0, empty_frames = 0, empty_no_match = 0, false_alarms = 0;
  std::vector<double> seconds;
};

double num(const json& j, const char* key) { return j.contains(key) && j[key].is_number() ? j[key].get<double>() : NAN; }

std::map<std::string, double> numbers(const json& j) {
  std::map<std::string, double> out;
  if (j.is_object())
    for (const auto& [k, v] : j.items())
      if (v.is_number()) out[k] = v.get<double>();
  return out;
}

void tally_record(const json& r, BatchTask task, Tally& t) {
  ++t.frames;
  const std::string id = r.value("id", "");
  if (r.value("status", "") != "ok") {
    t.failed.emplace_back(id, r.value("error", ""));
    return;
  }
  const json meta = r.value("meta", json::object());
  Item base;
  base.frame = r.value("frame", std::size_t{0});
  base.id = id;
  base.range_m = num(meta, "range_m");
  base.time_hours = num(meta, "time_hours");
  if (task == BatchTask::match) {
    for (const json& f : r.value("fits", json::array())) {
      if (!f.contains("success")) continue;  // no truth: nothing to judge
      Item it = base;
      it.model = f.value("model", "");
      it.verdict = f.value("verdict", "");
      it.ok = f["success"].get<bool>();
      it.errors = numbers(f.value("errors", json::object()));
      it.sigma = numbers(f.value("sigma", json::object()));
      t.items.push_back(std::move(it));
    }
    return;
  }
  const json vehicles = r.value("vehicles", json::array());
  std::size_t named = 0, right = 0;
  for (const json& c : r.value("candidates", json::array())) named += c.value("verdict", "") != "no match";
  for (const json& v : vehicles) {
    Item it = base;
    it.model = v.value("model", "");
    it.detected = v.value("detected", false);
    it.named = v.contains("named") && v["named"].is_string() ? v["named"].get<std::string>() : "";
    it.ok = v.value("right", false);
    it.errors = numbers(v.value("errors", json::object()));
    right += !it.named.empty();
    t.items.push_back(std::move(it));
  }
  t.false_alarms += named > right ? named - right : 0;
  if (vehicles.empty()) ++t.empty_frames, t.empty_no_match += r.value("verdict", "") == "no match";
}

std::string band_of_range(double r) {
  if (!std::isfinite(r)) return "unknown";
  if (r < 60) return "< 60 m";
  if (r < 100) return "60-100 m";
  if (r < 150) return "100-150 m";
  if (r < 200) return "150-200 m";
  return ">= 200 m";
}
std::string band_of_time(double h) {
  if (!std::isfinite(h)) return "unknown";
  if (h < 9) return "< 09 h";
  if (h < 12) return "09-12 h";
  if (h < 15) return "12-15 h";
  return ">= 15 h";
}

const std::vector<std::string> kRangeBands = {"< 60 m", "60-100 m", "100-150 m", "150-200 m", ">= 200 m", "unknown"};
const std::vector<std::string> kTimeBands = {"< 09 h", "09-12 h", "12-15 h", ">= 15 h", "unknown"};

// Success of the items grouped by `key`: the groups in `order`'s order, then any others
// in name order.
template <class Key>
std::vector<Bar> bars_by(const std::vector<Item>& items, Key key, const std::vector<std::string>& order = {}) {
  std::map<std::string, std::pair<int, int>> g;  // ok, all
  for (const Item& it : items) {
    auto& [ok, all] = g[key(it)];
    ok += it.ok, ++all;
  }
  const auto rank = [&](const std::string& k) { return std::find(order.begin(), order.end(), k) - order.begin(); };
  std::vector<std::string> keys;
  for (const auto& [k, v] : g) keys.push_back(k);
  std::stable_sort(keys.begin(), keys.end(), [&](const std::string& a, const std::string& b) { return rank(a) < rank(b); });
  std::vector<Bar> out;
  for (const std::string& k : keys) {
    const auto [ok, all] = g[k];
    out.push_back({k, double(ok) / all, std::to_string(ok) + "/" + std::to_string(all)});
  }
  return out;
}

std::string png_uri(const cv::Mat& img) {
  std::vector<unsigned char> png;
  cv::imencode(".png", img, png);
  return "data:image/png;base64," + base64(png);
}

std::string html_escape(const std::string& s) {
  std::string out;
  for (const char c : s) out += c == '<' ? "&lt;" : c == '>' ? "&gt;" : c == '&' ? "&amp;" : c == '"' ? "&quot;" : std::string(1, c);
  return out;
}

std::string img(const cv::Mat& m, const std::string& alt) { return "<img alt=\"" + html_escape(alt) + "\" src=\"" + png_uri(m) + "\">\n"; }

Rigid3 pose_from(const json& p) {
  const json& t = p.at("translation_m");
  const json& a = p.at("heading_pitch_roll_deg");
  const double k = M_PI / 180;
  return Rigid3(rotation_from_heading_pitch_roll(a[0].get<double>() * k, a[1].get<double>() * k, a[2].get<double>() * k),
                Eigen::Vector3d(t[0].get<double>(), t[1].get<double>(), t[2].get<double>()));
}

// The frame's scene at the record's result: the refined platform (match on the paper's
// rig), each fitted model's pose (a lidar fit), or each named candidate's best model
// (recognize) in place of the scene's models.
Scene scene_at_result(const DatasetFrame& frame, const json& r, const BatchOptions& o) {
  Scene s = load_scene(frame.scene);
  if (o.task == BatchTask::match) {
    for (const json& f : r.value("fits", json::array())) {
      if (f.contains("platform_from_world")) s.platform_from_world = pose_from(f["platform_from_world"]);
      if (f.contains("world_from_model"))
        for (ModelEntry& m : s.models)
          if (m.name == f.value("model", "")) m.world_from_model = pose_from(f["world_from_model"]);
    }
    return s;
  }
  const std::vector<ModelEntry> library = model_library_entries(o.models);
  s.models.clear();
  s.truth.reset();
  for (const json& c : r.value("candidates", json::array())) {
    if (c.value("verdict", "") == "no match" || !c.contains("best_pose")) continue;
    for (const ModelEntry& e : library)
      if (e.name == c.value("best", "")) {
        ModelEntry m = e;
        m.world_from_model = pose_from(c["best_pose"]);
        s.models.push_back(m);
      }
  }
  return s;
}

// A thumbnail of the frame at its result: the first overlay its data allows.
cv::Mat thumbnail(HeadlessRenderer& renderer, const Scene& scene) {
  const SceneViews views(scene);
  ViewOptions vo;
  vo.zoom_to_model = !scene.models.empty();
  for (const char* name : {"color-overlay", "lidar-over-color", "flir-overlay", "range-vs-model", "color"})
    if (views.unavailable_reason(name).empty()) {
      const Display d = views.build(name, vo);
      cv::Mat rgb = renderer.render(d, 320, 240), bgr;
      cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
      return bgr;
    }
  return {};
}

}  // namespace

std::string base64(const std::vector<unsigned char>& b) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((b.size() + 2) / 3 * 4);
  for (std::size_t i = 0; i < b.size(); i += 3) {
    const unsigned v = (b[i] << 16) | ((i + 1 < b.size() ? b[i + 1] : 0) << 8) | (i + 2 < b.size() ? b[i + 2] : 0);
    out += k[(v >> 18) & 63];
    out += k[(v >> 12) & 63];
    out += i + 1 < b.size() ? k[(v >> 6) & 63] : '=';
    out += i + 2 < b.size() ? k[v & 63] : '=';
  }
  return out;
}

namespace {

// The plots of a match batch.
std::string match_sections(const Tally& t) {
  std::ostringstream h;
  std::size_t ok = 0;
  for (const Item& it : t.items) ok += it.ok;
  h << "<h2>Success</h2><p>" << ok << " of " << t.items.size() << " judged fits within the success rule";
  if (!t.items.empty()) h << " (" << std::fixed << std::setprecision(1) << 100.0 * ok / t.items.size() << "%)";
  h << ".</p>\n";
  h << img(bar_plot("success by range band", bars_by(t.items, [](const Item& i) { return band_of_range(i.range_m); }, kRangeBands)), "success by range");
  h << img(bar_plot("success by model", bars_by(t.items, [](const Item& i) { return i.model; })), "success by model");
  h << img(bar_plot("success by time of day", bars_by(t.items, [](const Item& i) { return band_of_time(i.time_hours); }, kTimeBands)), "success by time");
  h << "<h2>Errors against the truth</h2>\n";
  const std::vector<std::tuple<std::string, std::string, double, double>> params = {
      {"position_m", "position error, m", 1.0, 0.25}, {"heading_deg", "heading error, deg", 10.0, 2.0},
      {"tilt_deg", "tilt error, deg", 5.0, 1.0},     {"flir_px", "FLIR offset error, px", 5.0, 1.0},
      {"ladar_px", "LADAR offset error, px", 2.5, 0.5}, {"centre_m", "centre error (lidar fit), m", 1.0, 0.3}};
  for (const auto& [key, label, x_max, threshold] : params) {
    Series s{key, {}};
    for (const Item& it : t.items)
      if (it.errors.contains(key)) s.values.push_back(it.errors.at(key));
    if (!s.values.empty()) h << img(cdf_plot("CDF of the " + label, label, {s}, x_max, threshold), key);
  }
  h << "<h2>Confidence calibration</h2>\n";
  h << img(bar_plot("success by verdict", bars_by(t.items, [](const Item& i) { return i.verdict; })), "success by verdict");
  std::vector<Bar> within;
  int n = 0, k1 = 0, k2 = 0, k3 = 0;
  for (const Item& it : t.items) {
    const auto e = it.errors.find("heading_deg");
    const auto s = it.sigma.contains("dheading") ? it.sigma.find("dheading") : it.sigma.find("heading_deg");
    if (e == it.errors.end() || s == it.sigma.end() || !(s->second > 0)) continue;
    ++n, k1 += e->second <= s->second, k2 += e->second <= 2 * s->second, k3 += e->second <= 3 * s->second;
  }
  if (n > 0) {
    within = {{"1 sigma (68%)", double(k1) / n, std::to_string(k1) + "/" + std::to_string(n)},
              {"2 sigma (95%)", double(k2) / n, std::to_string(k2) + "/" + std::to_string(n)},
              {"3 sigma (99.7%)", double(k3) / n, std::to_string(k3) + "/" + std::to_string(n)}};
    h << img(bar_plot("heading error within k sigma of the confidence", within), "calibration");
  }
  return h.str();
}

// The plots of a recognize batch.
std::string recognize_sections(const Tally& t) {
  std::ostringstream h;
  std::size_t detected = 0, right = 0;
  for (const Item& it : t.items) detected += it.detected, right += it.ok;
  const auto pct = [](std::size_t a, std::size_t b) { return b ? 100.0 * a / b : 0.0; };
  h << std::fixed << std::setprecision(1) << "<h2>Recognition</h2><p>" << t.items.size() << " true vehicles: detected " << detected << " ("
    << pct(detected, t.items.size()) << "%), named right " << right << " (" << pct(right, t.items.size()) << "%); false alarms "
    << t.false_alarms << " in " << t.frames << " frames (" << std::setprecision(3) << (t.frames ? double(t.false_alarms) / t.frames : 0)
    << " per frame); frames without a vehicle: " << t.empty_frames << ", \"no match\" on " << t.empty_no_match << ".</p>\n";
  h << img(bar_plot("named right by range band", bars_by(t.items, [](const Item& i) { return band_of_range(i.range_m); }, kRangeBands)), "by range");
  h << img(bar_plot("named right by model", bars_by(t.items, [](const Item& i) { return i.model; })), "by model");
  h << img(bar_plot("named right by time of day", bars_by(t.items, [](const Item& i) { return band_of_time(i.time_hours); }, kTimeBands)), "by time");
  std::vector<std::string> rows, cols;
  for (const Item& it : t.items) {
    if (std::find(rows.begin(), rows.end(), it.model) == rows.end()) rows.push_back(it.model);
    if (!it.named.empty() && std::find(cols.begin(), cols.end(), it.named) == cols.end()) cols.push_back(it.named);
  }
  std::sort(rows.begin(), rows.end());
  std::sort(cols.begin(), cols.end());
  cols.push_back("none");
  std::vector<std::vector<int>> counts(rows.size(), std::vector<int>(cols.size(), 0));
  for (const Item& it : t.items) {
    const auto r = std::find(rows.begin(), rows.end(), it.model) - rows.begin();
    const auto c = it.named.empty() ? cols.size() - 1 : static_cast<std::size_t>(std::find(cols.begin(), cols.end(), it.named) - cols.begin());
    ++counts[static_cast<std::size_t>(r)][c];
  }
  if (!rows.empty()) h << "<h2>Confusion matrix</h2>\n" << img(confusion_plot(rows, cols, counts), "confusion matrix");
  Series centre{"centre_m", {}};
  for (const Item& it : t.items)
    if (it.ok && it.errors.contains("centre_m")) centre.values.push_back(it.errors.at("centre_m"));
  if (!centre.values.empty()) h << img(cdf_plot("CDF of the named vehicles' centre error", "centre error, m", {centre}, 1.0, 0.3), "centre");
  return h.str();
}

}  // namespace

std::string write_report(const std::vector<DatasetFrame>& frames, const std::string& out_dir, const BatchOptions& o, const ReportOptions& ro) {
  Tally t;
  std::vector<std::pair<double, std::size_t>> badness;  // per frame index: how bad (for the worst thumbnails)
  std::map<std::size_t, json> records_of_worst;
  {
    std::ifstream in(fs::path(out_dir) / "results.jsonl", std::ios::binary);
    if (!in) throw InputError((fs::path(out_dir) / "results.jsonl").string(), "results", "cannot be read");
    std::string line;
    while (std::getline(in, line)) {
      const json r = json::parse(line);
      const std::size_t before = t.items.size();
      tally_record(r, o.task, t);
      double bad = 0;
      for (std::size_t i = before; i < t.items.size(); ++i) {
        const Item& it = t.items[i];
        bad = std::max(bad, it.ok ? 0.0 : 1.0 + (it.errors.contains("position_m") ? it.errors.at("position_m") : it.errors.contains("centre_m") ? it.errors.at("centre_m") : 0.0));
      }
      if (bad > 0) badness.emplace_back(bad, r.value("frame", std::size_t{0}));
    }
  }
  {
    std::ifstream in(fs::path(out_dir) / "timings.jsonl", std::ios::binary);
    std::string line;
    std::getline(in, line);  // header
    while (std::getline(in, line)) {
      const json j = json::parse(line, nullptr, false);
      if (j.is_object() && j.contains("seconds") && j["seconds"].is_number()) t.seconds.push_back(j["seconds"].get<double>());
    }
  }
  std::ostringstream h;
  h << "<!DOCTYPE html><html><head><meta charset=\"utf-8\"><title>ModelView batch report</title>"
       "<style>body{font-family:sans-serif;margin:20px;max-width:1340px}img{margin:4px;border:1px solid #ddd}"
       "table{border-collapse:collapse}td,th{border:1px solid #ccc;padding:3px 8px;font-size:13px}</style></head><body>\n";
  h << "<h1>ModelView batch: " << to_string(o.task) << "</h1><p>" << t.frames << " frames, " << t.failed.size() << " failed. Results: "
    << "<a href=\"results.csv\">results.csv</a>, <a href=\"results.jsonl\">results.jsonl</a>.</p>\n";
  h << (o.task == BatchTask::match ? match_sections(t) : recognize_sections(t));
  h << "<h2>Time per frame</h2>\n";
  if (!t.seconds.empty()) h << img(histogram_plot("seconds per frame", "seconds", t.seconds), "time histogram");
  if (!t.failed.empty()) {
    h << "<h2>Failed frames</h2><table><tr><th>frame</th><th>error</th></tr>\n";
    for (const auto& [id, err] : t.failed) h << "<tr><td>" << html_escape(id) << "</td><td>" << html_escape(err) << "</td></tr>\n";
    h << "</table>\n";
  }
  std::sort(badness.begin(), badness.end(), [](const auto& a, const auto& b) { return a.first != b.first ? a.first > b.first : a.second < b.second; });
  if (badness.size() > static_cast<std::size_t>(ro.worst)) badness.resize(static_cast<std::size_t>(ro.worst));
  if (!badness.empty()) {
    h << "<h2>Worst frames</h2>\n";
    std::unique_ptr<HeadlessRenderer> renderer;
    std::string why;
    if (ro.thumbnails) try {
        renderer = std::make_unique<HeadlessRenderer>(4);
      } catch (const std::exception& e) {
        why = e.what();
      }
    if (!renderer) h << "<p>(no thumbnails: " << html_escape(ro.thumbnails ? why : "not asked for") << ")</p>\n";
    // The worst frames' records, read again (only these few are kept).
    std::ifstream in(fs::path(out_dir) / "results.jsonl", std::ios::binary);
    std::string line;
    while (std::getline(in, line)) {
      const json r = json::parse(line);
      const std::size_t f = r.value("frame", std::size_t{0});
      for (const auto& b : badness)
        if (b.second == f) records_of_worst[f] = r;
    }
    for (const auto& [bad, f] : badness) {
      if (f >= frames.size()) continue;
      const std::string link = fs::relative(fs::absolute(frames[f].scene), fs::absolute(out_dir)).string();
      h << "<div style=\"display:inline-block;vertical-align:top;margin:4px\"><a href=\"" << html_escape(link) << "\">";
      try {
        const cv::Mat thumb = renderer ? thumbnail(*renderer, scene_at_result(frames[f], records_of_worst[f], o)) : cv::Mat();
        if (!thumb.empty()) h << img(thumb, frames[f].id);
      } catch (const std::exception& e) {
        h << "(" << html_escape(e.what()) << ")";
      }
      h << "<br>" << html_escape(frames[f].id) << "</a></div>\n";
    }
  }
  // For tests and people alike: how many of the page's images the browser decoded.
  h << "<script>window.addEventListener('load',()=>{const i=[...document.images];"
       "document.body.dataset.imagesLoaded=i.filter(x=>x.complete&&x.naturalWidth>0).length+'/'+i.length;});</script>\n";
  h << "</body></html>\n";
  const std::string path = (fs::path(out_dir) / "report.html").string();
  write_file_atomically(path, h.str());
  return path;
}

}  // namespace mv::batch
