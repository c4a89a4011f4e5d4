#include "apps/batch/results.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "apps/batch/journal.h"
#include "geometry/error.h"
#include "geometry/file_io.h"

namespace mv::batch {
namespace {

using json = nlohmann::json;
namespace fs = std::filesystem;

std::string field(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string out = "\"";
  for (const char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

// A JSON value as a CSV field: numbers in full precision, null and absent empty.
std::string value(const json& j) {
  if (j.is_null()) return "";
  if (j.is_string()) return field(j.get<std::string>());
  if (j.is_boolean()) return j.get<bool>() ? "1" : "0";
  return j.dump();
}

std::string at(const json& j, const std::string& pointer) {
  const json::json_pointer p(pointer);
  return j.contains(p) ? value(j[p]) : "";
}

std::string row(const std::vector<std::string>& fields) {
  std::string out;
  for (std::size_t i = 0; i < fields.size(); ++i) out += (i ? "," : "") + fields[i];
  return out + "\n";
}

const std::vector<std::string>& match_columns() {
  static const std::vector<std::string> c = {
      "frame", "id", "status", "model", "verdict", "success",
      "err_position_m", "err_heading_deg", "err_tilt_deg", "err_flir_px", "err_ladar_px", "err_centre_m",
      "term_total", "term_range", "term_color", "term_flir", "fit_error",
      "tx_m", "ty_m", "tz_m", "heading_deg", "pitch_deg", "roll_deg",
      "flir_dx_px", "flir_dy_px", "ladar_dx_px", "ladar_dy_px",
      "sigma_dx", "sigma_dy", "sigma_dz", "sigma_heading", "sigma_pitch", "sigma_roll",
      "truth_range_m", "truth_heading_deg", "time_hours", "error"};
  return c;
}

const std::vector<std::string>& recognize_columns() {
  static const std::vector<std::string> c = {"frame", "id", "status", "verdict", "candidates", "named_candidates", "vehicle",
                                             "detected", "named", "right", "err_centre_m", "err_heading_deg",
                                             "truth_range_m", "truth_heading_deg", "time_hours", "error"};
  return c;
}

}  // namespace

std::string csv_header(BatchTask task) { return row(task == BatchTask::match ? match_columns() : recognize_columns()); }

std::string csv_rows(const json& r, BatchTask task) {
  const std::vector<std::string> head = {value(r.value("frame", json())), field(r.value("id", "")), field(r.value("status", ""))};
  const std::vector<std::string> meta = {at(r, "/meta/range_m"), at(r, "/meta/heading_deg"), at(r, "/meta/time_hours")};
  const std::string error = field(r.value("error", ""));
  std::string out;
  if (task == BatchTask::match) {
    const json fits = r.contains("fits") && r["fits"].is_array() && !r["fits"].empty() ? r["fits"] : json::array({json::object()});
    for (const json& f : fits) {
      const auto pose = f.contains("platform_from_world") ? "/platform_from_world" : "/world_from_model";
      std::vector<std::string> v = head;
      for (const char* p :
           {"/model", "/verdict", "/success", "/errors/position_m", "/errors/heading_deg", "/errors/tilt_deg", "/errors/flir_px",
            "/errors/ladar_px", "/errors/centre_m", "/terms/total", "/terms/range", "/terms/color", "/terms/flir", "/error"})
        v.push_back(at(f, p));
      for (int i = 0; i < 3; ++i) v.push_back(at(f, std::string(pose) + "/translation_m/" + std::to_string(i)));
      for (int i = 0; i < 3; ++i) v.push_back(at(f, std::string(pose) + "/heading_pitch_roll_deg/" + std::to_string(i)));
      for (const char* p : {"/offsets_px/flir/0", "/offsets_px/flir/1", "/offsets_px/ladar/0", "/offsets_px/ladar/1", "/sigma/dx",
                                   "/sigma/dy", "/sigma/dz", "/sigma/dheading", "/sigma/dpitch", "/sigma/droll"})
        v.push_back(at(f, p));
      if (!f.contains("sigma") || !f["sigma"].contains("dx")) {  // a lidar fit's sigmas
        v[v.size() - 6] = at(f, "/sigma/x_m"), v[v.size() - 4] = at(f, "/sigma/z_m"), v[v.size() - 3] = at(f, "/sigma/heading_deg");
      }
      v.insert(v.end(), meta.begin(), meta.end());
      v.push_back(error);
      out += row(v);
    }
    return out;
  }
  std::size_t named = 0, candidates = 0;
  if (r.contains("candidates") && r["candidates"].is_array())
    for (const json& c : r["candidates"]) ++candidates, named += c.value("verdict", "") != "no match";
  const json vehicles = r.contains("vehicles") && r["vehicles"].is_array() && !r["vehicles"].empty() ? r["vehicles"] : json::array({json::object()});
  for (const json& v : vehicles) {
    std::vector<std::string> f = head;
    f.push_back(at(r, "/verdict"));
    f.push_back(r.contains("candidates") ? std::to_string(candidates) : "");
    f.push_back(r.contains("candidates") ? std::to_string(named) : "");
    for (const char* p : {"/model", "/detected", "/named", "/right", "/errors/centre_m", "/errors/heading_deg"}) f.push_back(at(v, p));
    f.insert(f.end(), meta.begin(), meta.end());
    f.push_back(error);
    out += row(f);
  }
  return out;
}

void for_each_result(const std::vector<DatasetFrame>& frames, const std::string& journal_path, const std::function<void(const json&)>& visit) {
  std::map<std::string, std::uint64_t> offsets;
  {
    std::ifstream in(journal_path, std::ios::binary);
    if (!in) throw InputError(journal_path, "journal", "cannot be read");
    read_journal(
        in, journal_path, [](const json&) {},
        [&](const json& r, std::uint64_t at) { offsets[r["id"].get<std::string>()] = at; });
  }
  std::ifstream in(journal_path, std::ios::binary);
  std::string line;
  for (const DatasetFrame& f : frames) {
    const auto it = offsets.find(f.id);
    if (it == offsets.end()) continue;
    in.clear();
    in.seekg(static_cast<std::streamoff>(it->second));
    std::getline(in, line);
    visit(json::parse(line));
  }
}

ResultsSummary write_results(const std::vector<DatasetFrame>& frames, const std::string& journal_path, BatchTask task,
                             const std::string& out_dir) {
  ResultsSummary s;
  const std::string jsonl = (fs::path(out_dir) / "results.jsonl").string(), csv = (fs::path(out_dir) / "results.csv").string();
  write_atomically(jsonl, [&](const std::string& tmp_jsonl) {
    write_atomically(csv, [&](const std::string& tmp_csv) {
      std::ofstream j(tmp_jsonl, std::ios::binary), c(tmp_csv, std::ios::binary);
      c << csv_header(task);
      for_each_result(frames, journal_path, [&](const json& r) {
        j << r.dump() << "\n";
        c << csv_rows(r, task);
        ++s.frames;
        s.failed += r.value("status", "") != "ok";
      });
      if (!j.flush() || !c.flush()) throw InputError(out_dir, "results", "cannot be written (disk full?)");
    });
  });
  s.missing = frames.size() - s.frames;
  write_timings_csv(frames, out_dir);
  return s;
}

void write_timings_csv(const std::vector<DatasetFrame>& frames, const std::string& out_dir) {
  std::map<std::string, std::pair<double, int>> by_id;  // the last run's time of each frame
  {
    std::ifstream in(fs::path(out_dir) / "timings.jsonl", std::ios::binary);
    std::string line;
    std::getline(in, line);  // the header
    while (std::getline(in, line)) {
      const json t = json::parse(line, nullptr, /*allow_exceptions=*/false);
      if (t.is_object() && t.contains("id") && t["id"].is_string() && t.contains("seconds") && t["seconds"].is_number())
        by_id[t["id"].get<std::string>()] = {t["seconds"].get<double>(), t.value("rank", 0)};
    }
  }
  write_atomically((fs::path(out_dir) / "timings.csv").string(), [&](const std::string& tmp) {
    std::ofstream out(tmp, std::ios::binary);
    out << "frame,id,seconds,rank\n";
    for (std::size_t i = 0; i < frames.size(); ++i) {
      const auto it = by_id.find(frames[i].id);
      if (it != by_id.end()) out << i << "," << field(frames[i].id) << "," << it->second.first << "," << it->second.second << "\n";
    }
    if (!out.flush()) throw InputError(out_dir, "timings.csv", "cannot be written (disk full?)");
  });
}

}  // namespace mv::batch
