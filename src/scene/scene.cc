#include "scene/scene.h"

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <initializer_list>
#include <numbers>
#include <set>
#include <sstream>

#include "cad/brlcad_model.h"
#include "geometry/error.h"
#include "geometry/file_io.h"
#include "geometry/fort_carson.h"
#include "model/builtin.h"
#include "sensor/image.h"
#include "sensor/point_cloud_io.h"

namespace mv {
namespace fs = std::filesystem;

namespace {

constexpr std::string_view kBuiltinPrefix = "builtin:";
constexpr double kDeg = std::numbers::pi / 180.0;
// Hand-typed quaternions are rounded; this catches typos like [1, 0, 0, 1] without
// rejecting [0.7071, 0, 0.7071, 0].
constexpr double kQuaternionNormTol = 1e-3;
// Heading, pitch and roll beyond ten turns are typos, and sin/cos lose precision there.
constexpr double kMaxAngleDeg = 3600;
// The scene file itself: text written by people or by ModelView, never this large.
constexpr std::uintmax_t kMaxSceneFileBytes = std::uintmax_t{16} << 20;

bool is_builtin(std::string_view source) { return source.starts_with(kBuiltinPrefix); }

std::string join(const std::vector<std::string>& items) {
  std::string s;
  for (const auto& i : items) s += (s.empty() ? "" : ", ") + i;
  return s;
}

std::string child(const std::string& key, std::string_view name) {
  return key.empty() ? std::string(name) : key + "." + std::string(name);
}
std::string index(const std::string& key, std::size_t i) { return key + "[" + std::to_string(i) + "]"; }

std::string describe(const YAML::Node& n) {
  switch (n.Type()) {
    case YAML::NodeType::Null: return "an empty value";
    case YAML::NodeType::Scalar: return "'" + n.Scalar() + "'";
    case YAML::NodeType::Sequence: return "a sequence";
    case YAML::NodeType::Map: return "a mapping";
    case YAML::NodeType::Undefined: break;
  }
  return "nothing";
}

// Parses a YAML plain scalar as a double: decimal or exponent notation, YAML's
// .inf/.nan spellings, and the C spellings (nan, inf) so they can be rejected by name.
std::optional<double> parse_double(std::string s) {
  if (s.empty()) return std::nullopt;
  std::string lower = s;
  std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return std::tolower(c); });
  if (lower == ".nan") return std::nan("");
  if (lower == ".inf" || lower == "+.inf") return HUGE_VAL;
  if (lower == "-.inf") return -HUGE_VAL;
  if (s[0] == '+') s.erase(0, 1);
  double v = 0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v, std::chars_format::general);
  if (ec != std::errc() || end != s.data() + s.size()) return std::nullopt;
  return v;
}

// Shortest text that reads back as exactly the same double.
std::string number_text(double v) {
  char buf[64];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
  return ec == std::errc() ? std::string(buf, end) : std::to_string(v);
}

// The strict reader: every failure names the file, the key path, the problem and
// the line where the offending node starts.
class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}
  const std::string& file() const { return file_; }

  [[noreturn]] void fail(const std::string& key, const YAML::Node& at, const std::string& problem) const {
    std::string where;
    if (at.IsDefined()) {
      const YAML::Mark m = at.Mark();
      if (!m.is_null()) where = " (line " + std::to_string(m.line + 1) + ")";
    }
    throw InputError(file_, key, problem + where);
  }

  void expect_map(const YAML::Node& n, const std::string& key) const {
    if (!n.IsMap()) fail(key, n, "expected a mapping (key: value lines), got " + describe(n));
  }
  void expect_sequence(const YAML::Node& n, const std::string& key) const {
    if (!n.IsSequence()) fail(key, n, "expected a sequence (a list), got " + describe(n));
  }

  // Rejects unknown and repeated keys of a mapping.
  void check_keys(const YAML::Node& map, const std::string& key, std::initializer_list<std::string_view> allowed) const {
    expect_map(map, key);
    std::set<std::string> seen;
    for (const auto& kv : map) {
      if (!kv.first.IsScalar()) fail(key, kv.first, "keys must be plain names, got " + describe(kv.first));
      const std::string name = kv.first.Scalar();
      if (std::find(allowed.begin(), allowed.end(), name) == allowed.end()) {
        std::vector<std::string> names(allowed.begin(), allowed.end());
        fail(child(key, name), kv.first, "unknown key '" + name + "' (allowed here: " + join(names) + ")");
      }
      if (!seen.insert(name).second) fail(child(key, name), kv.first, "key '" + name + "' appears twice");
    }
  }

  YAML::Node required(const YAML::Node& map, const std::string& key, const char* name) const {
    YAML::Node n = map[name];
    if (!n.IsDefined()) fail(child(key, name), map, std::string("missing required key '") + name + "'");
    return n;
  }

  double number(const YAML::Node& n, const std::string& key) const {
    if (!n.IsScalar()) fail(key, n, "expected a number, got " + describe(n));
    const auto v = n.Tag() == "!" ? std::nullopt : parse_double(n.Scalar());
    if (!v) fail(key, n, "expected a number, got " + describe(n));
    if (!std::isfinite(*v)) fail(key, n, "must be a finite number, got " + n.Scalar());
    return *v;
  }
  double positive(const YAML::Node& n, const std::string& key) const {
    const double v = number(n, key);
    if (v <= 0) fail(key, n, "must be positive, got " + n.Scalar());
    return v;
  }
  double non_negative(const YAML::Node& n, const std::string& key) const {
    const double v = number(n, key);
    if (v < 0) fail(key, n, "must not be negative, got " + n.Scalar());
    return v;
  }
  int integer(const YAML::Node& n, const std::string& key) const {
    const double v = number(n, key);
    int i = 0;
    const std::string& s = n.Scalar();
    const char* begin = s.data() + (s[0] == '+' ? 1 : 0);
    const auto [end, ec] = std::from_chars(begin, s.data() + s.size(), i);
    if (ec != std::errc() || end != s.data() + s.size())
      fail(key, n, "expected a whole number, got " + (std::abs(v) > 1e9 ? "a number out of range" : describe(n)));
    return i;
  }
  int positive_integer(const YAML::Node& n, const std::string& key) const {
    const int i = integer(n, key);
    if (i <= 0) fail(key, n, "must be positive, got " + n.Scalar());
    return i;
  }
  bool boolean(const YAML::Node& n, const std::string& key) const {
    if (n.IsScalar() && n.Scalar() == "true") return true;
    if (n.IsScalar() && n.Scalar() == "false") return false;
    fail(key, n, "expected true or false, got " + describe(n));
  }
  std::string string(const YAML::Node& n, const std::string& key) const {
    if (!n.IsScalar()) fail(key, n, "expected a string, got " + describe(n));
    if (n.Scalar().empty()) fail(key, n, "must not be empty");
    return n.Scalar();
  }
  // A name shown to people (sensors, models): printable, one line.
  std::string name(const YAML::Node& n, const std::string& key) const {
    std::string s = string(n, key);
    for (unsigned char c : s)
      if (c < 0x20 || c == 0x7f) fail(key, n, "must not contain control characters (found byte " + std::to_string(c) + ")");
    if (s.size() > 256) fail(key, n, "is " + std::to_string(s.size()) + " characters long; names are at most 256");
    return s;
  }
  template <class Enum>
  Enum choice(const YAML::Node& n, const std::string& key, std::optional<Enum> (*from)(std::string_view),
              std::initializer_list<Enum> all) const {
    const std::string s = string(n, key);
    if (const auto e = from(s)) return *e;
    std::vector<std::string> names;
    for (Enum e : all) names.push_back(to_string(e));
    fail(key, n, "unknown value '" + s + "' (allowed: " + join(names) + ")");
  }

  std::vector<double> numbers(const YAML::Node& n, const std::string& key, std::size_t count, const char* shape) const {
    if (!n.IsSequence() || n.size() != count)
      fail(key, n, "expected " + std::to_string(count) + " numbers " + shape + ", got " +
                       (n.IsSequence() ? std::to_string(n.size()) + " items" : describe(n)));
    std::vector<double> v;
    for (std::size_t i = 0; i < count; ++i) v.push_back(number(n[i], index(key, i)));
    return v;
  }

  // {translation: [x, y, z], rotation: {quaternion_wxyz: [...]} or {heading_pitch_roll_deg: [...]}}
  Rigid3 pose(const YAML::Node& n, const std::string& key) const {
    check_keys(n, key, {"translation", "rotation"});
    Rigid3 r;
    if (const YAML::Node t = n["translation"]) {
      const auto v = numbers(t, child(key, "translation"), 3, "[x, y, z] (metres)");
      r.translation = {v[0], v[1], v[2]};
    }
    if (const YAML::Node rot = n["rotation"]) {
      const std::string rkey = child(key, "rotation");
      check_keys(rot, rkey, {"quaternion_wxyz", "heading_pitch_roll_deg"});
      const YAML::Node q = rot["quaternion_wxyz"], hpr = rot["heading_pitch_roll_deg"];
      if (q && hpr) fail(rkey, rot, "give either quaternion_wxyz or heading_pitch_roll_deg, not both");
      if (!q && !hpr) fail(rkey, rot, "give quaternion_wxyz or heading_pitch_roll_deg");
      if (q) {
        const std::string qkey = child(rkey, "quaternion_wxyz");
        const auto v = numbers(q, qkey, 4, "[w, x, y, z]");
        const Eigen::Quaterniond quat(v[0], v[1], v[2], v[3]);
        const double norm = quat.norm();
        if (std::abs(norm - 1.0) > kQuaternionNormTol)
          fail(qkey, q, "quaternion must have unit length, its norm is " + number_text(norm));
        r.rotation = norm == 1.0 ? quat : quat.normalized();
      } else {
        const auto v = numbers(hpr, child(rkey, "heading_pitch_roll_deg"), 3, "[heading, pitch, roll] (degrees)");
        for (int i = 0; i < 3; ++i)
          if (std::abs(v[i]) > kMaxAngleDeg)
            fail(index(child(rkey, "heading_pitch_roll_deg"), i), hpr[i],
                 "angle " + hpr[i].Scalar() + " deg is beyond +-" + number_text(kMaxAngleDeg) + " deg");
        r.rotation = rotation_from_heading_pitch_roll(v[0] * kDeg, v[1] * kDeg, v[2] * kDeg);
      }
    }
    if (const auto problem = pose_problem(r)) fail(child(key, "translation"), n["translation"] ? n["translation"] : n, *problem);
    return r;
  }

 private:
  std::string file_;
};

// Rewrites a Rig's InputError ("<rig>", "<sensor name>.<field>") into the scene's terms.
[[noreturn]] void rethrow_rig_error(const InputError& e, const std::string& file, const std::vector<SensorEntry>& sensors) {
  for (std::size_t i = 0; i < sensors.size(); ++i) {
    const std::string& name = sensors[i].sensor.name;
    if (e.key() == name || e.key().starts_with(name + "."))
      throw InputError(file, index("sensors", i) + e.key().substr(name.size()), e.problem());
  }
  throw InputError(file, "sensors", e.problem());
}

RangeUnits parse_range_units(const Reader& rd, const YAML::Node& n, const std::string& key) {
  rd.check_keys(n, key, {"encoding", "max_range_ft", "max_range_m", "max_raw"});
  RangeUnits u;
  if (const YAML::Node e = n["encoding"]) {
    const std::string s = rd.string(e, child(key, "encoding"));
    if (s == "raw_counts") u.encoding = RangeUnits::Encoding::raw_counts;
    else if (s == "millimetres") u.encoding = RangeUnits::Encoding::millimetres;
    else rd.fail(child(key, "encoding"), e, "unknown value '" + s + "' (allowed: raw_counts, millimetres)");
  }
  const YAML::Node ft = n["max_range_ft"], m = n["max_range_m"];
  if (ft && m) rd.fail(key, n, "give either max_range_ft or max_range_m, not both");
  if (ft) u.max_range_m = rd.positive(ft, child(key, "max_range_ft")) * fort_carson::kMetresPerFoot;
  if (m) u.max_range_m = rd.positive(m, child(key, "max_range_m"));
  if (const YAML::Node r = n["max_raw"]) {
    u.max_raw = rd.positive_integer(r, child(key, "max_raw"));
    // Range files are 16-bit.
    if (u.max_raw > 65535) rd.fail(child(key, "max_raw"), r, "must be at most 65535 (16-bit samples), got " + r.Scalar());
  }
  return u;
}

Pinhole parse_intrinsics(const Reader& rd, const YAML::Node& n, const std::string& key) {
  rd.check_keys(n, key, {"su", "sv", "tu", "tv", "width", "height", "distortion"});
  Pinhole k;
  k.su = rd.positive(rd.required(n, key, "su"), child(key, "su"));
  k.sv = rd.positive(rd.required(n, key, "sv"), child(key, "sv"));
  k.tu = rd.number(rd.required(n, key, "tu"), child(key, "tu"));
  k.tv = rd.number(rd.required(n, key, "tv"), child(key, "tv"));
  k.width = rd.positive_integer(rd.required(n, key, "width"), child(key, "width"));
  k.height = rd.positive_integer(rd.required(n, key, "height"), child(key, "height"));
  if (const YAML::Node d = n["distortion"]) {
    const std::string dkey = child(key, "distortion");
    rd.check_keys(d, dkey, {"k1", "k2", "p1", "p2", "k3"});
    const auto coeff = [&](const char* name) { return d[name] ? rd.number(d[name], child(dkey, name)) : 0.0; };
    k.distortion = {coeff("k1"), coeff("k2"), coeff("p1"), coeff("p2"), coeff("k3")};
  }
  validate(k, rd.file(), key);
  return k;
}

// Data and model files must exist when a scene is loaded from disk, so a typo shows
// up at once and not when a view first needs the file.
void check_file(const Reader& rd, const Scene& scene, const YAML::Node& at, const std::string& key,
                const std::string& relative) {
  try {
    require_readable_file(scene.resolve(relative));
  } catch (const InputError& e) {
    rd.fail(key, at, "file '" + e.file() + "': " + e.problem());
  }
}

// A spinning lidar (geometry/spinning_lidar.h): the beam table given in full or as an
// even fan, the azimuth grid, the range limit. Angles in degrees.
SpinningLidar parse_lidar(const Reader& rd, const YAML::Node& n, const std::string& key) {
  rd.check_keys(n, key, {"beam_elevations_deg", "beams", "columns", "azimuth_start_deg", "azimuth_step_deg",
                         "clockwise", "max_range_m"});
  constexpr double kDeg = std::numbers::pi / 180;
  SpinningLidar l;
  const YAML::Node table = n["beam_elevations_deg"], even = n["beams"];
  if (bool(table) == bool(even)) rd.fail(key, n, "give the beams as either beam_elevations_deg or beams, not both");
  if (table) {
    if (!table.IsSequence() || table.size() < 1 || table.size() > 1024)
      rd.fail(child(key, "beam_elevations_deg"), table, "must be a list of 1 to 1024 angles (degrees, top first)");
    for (std::size_t i = 0; i < table.size(); ++i)
      l.beam_elevation_rad.push_back(rd.number(table[i], index(child(key, "beam_elevations_deg"), i)) * kDeg);
  } else {
    const std::string bkey = child(key, "beams");
    rd.check_keys(even, bkey, {"count", "top_deg", "bottom_deg"});
    const int count = rd.positive_integer(rd.required(even, bkey, "count"), child(bkey, "count"));
    if (count > 1024) rd.fail(child(bkey, "count"), even["count"], "must be at most 1024");
    l.beam_elevation_rad = SpinningLidar::even_beams(count, rd.number(rd.required(even, bkey, "top_deg"), child(bkey, "top_deg")),
                                                     rd.number(rd.required(even, bkey, "bottom_deg"), child(bkey, "bottom_deg")));
  }
  l.azimuth_count = rd.positive_integer(rd.required(n, key, "columns"), child(key, "columns"));
  l.azimuth_start_rad = (n["azimuth_start_deg"] ? rd.number(n["azimuth_start_deg"], child(key, "azimuth_start_deg")) : 180) * kDeg;
  l.azimuth_step_rad = n["azimuth_step_deg"] ? rd.positive(n["azimuth_step_deg"], child(key, "azimuth_step_deg")) * kDeg
                                             : 2 * std::numbers::pi / l.azimuth_count;
  if (const YAML::Node c = n["clockwise"]) l.clockwise = rd.boolean(c, child(key, "clockwise"));
  if (const YAML::Node m = n["max_range_m"]) l.max_range_m = rd.positive(m, child(key, "max_range_m"));
  try {
    l.validate();
  } catch (const InputError& e) {
    rd.fail(child(key, e.key()), n, e.problem());
  }
  return l;
}

// Unordered points (geometry/unordered_points.h): their resolution and range limit.
UnorderedPoints parse_points(const Reader& rd, const YAML::Node& n, const std::string& key) {
  rd.check_keys(n, key, {"resolution_deg", "max_range_m"});
  UnorderedPoints u;
  if (const YAML::Node r = n["resolution_deg"]) u.resolution_rad = rd.positive(r, child(key, "resolution_deg")) * std::numbers::pi / 180;
  if (const YAML::Node m = n["max_range_m"]) u.max_range_m = rd.positive(m, child(key, "max_range_m"));
  try {
    u.validate();
  } catch (const InputError& e) {
    rd.fail(child(key, e.key()), n, e.problem());
  }
  return u;
}

SensorEntry parse_sensor(const Reader& rd, const Scene& scene, const YAML::Node& n, const std::string& key,
                         bool check_files) {
  rd.check_keys(n, key, {"name", "kind", "intrinsics", "lidar", "points", "sensor_from_platform", "data", "range_units"});
  SensorEntry s;
  s.sensor.name = rd.name(rd.required(n, key, "name"), child(key, "name"));
  s.sensor.kind = rd.choice<SensorKind>(rd.required(n, key, "kind"), child(key, "kind"), sensor_kind_from_string,
                                        {SensorKind::color, SensorKind::thermal, SensorKind::range});
  const YAML::Node spinning = n["lidar"], points = n["points"];
  const YAML::Node lidar = spinning ? spinning : points;  // either is a lidar: its data a point cloud
  if (int(bool(spinning)) + int(bool(points)) + int(bool(n["intrinsics"])) > 1)
    rd.fail(key, n, "a sensor has one of intrinsics (a pinhole), lidar (a spinning lidar) or points (unordered points)");
  if (lidar) {
    const std::string lkey = child(key, spinning ? "lidar" : "points");
    if (s.sensor.kind != SensorKind::range)
      rd.fail(lkey, lidar, std::string("a lidar is a range sensor, this one is of kind ") + to_string(s.sensor.kind));
    if (n["range_units"]) rd.fail(child(key, "range_units"), n["range_units"], "a lidar's data is a point cloud, in metres");
    if (spinning) s.sensor.model = parse_lidar(rd, spinning, lkey);
    else s.sensor.model = parse_points(rd, points, lkey);
  } else {
    s.sensor.model = parse_intrinsics(rd, rd.required(n, key, "intrinsics"), child(key, "intrinsics"));
  }
  if (const YAML::Node p = n["sensor_from_platform"])
    s.sensor.sensor_from_platform = rd.pose(p, child(key, "sensor_from_platform"));
  if (const YAML::Node d = n["data"]) {
    s.data_file = rd.string(d, child(key, "data"));
    if (lidar && !cloud_format_of(s.data_file))
      rd.fail(child(key, "data"), d, "a lidar's data is a point cloud (.pcd, .ply, KITTI .bin, nuScenes .pcd.bin)");
    if (check_files) check_file(rd, scene, d, child(key, "data"), s.data_file);
  }
  if (const YAML::Node u = n["range_units"]) {
    if (s.sensor.kind != SensorKind::range)
      rd.fail(child(key, "range_units"), u,
              std::string("range_units apply only to range sensors, this one is of kind ") + to_string(s.sensor.kind));
    s.range_units = parse_range_units(rd, u, child(key, "range_units"));
  }
  return s;
}

ModelEntry parse_model(const Reader& rd, const Scene& scene, const YAML::Node& n, const std::string& key,
                       bool check_files, int version) {
  rd.check_keys(n, key, {"name", "source", "object", "tolerance_object_relative", "tolerance_relative", "tolerance_absolute_mm",
                         "tolerance_normal_deg", "up", "forward", "metres_per_unit", "merge_angle_deg",
                         "coplanar_tolerance_m", "weld_tolerance_m", "fit_size_m", "origin", "world_from_model"});
  ModelEntry m;
  m.name = rd.name(rd.required(n, key, "name"), child(key, "name"));
  const YAML::Node src = rd.required(n, key, "source");
  m.source = rd.string(src, child(key, "source"));
  if (is_builtin(m.source)) {
    const std::string b = m.source.substr(kBuiltinPrefix.size());
    const auto names = builtin_model_names();
    if (std::find(names.begin(), names.end(), b) == names.end())
      rd.fail(child(key, "source"), src, "unknown built-in model '" + b + "' (known: builtin:" + [&] {
        std::string s;
        for (const auto& x : names) s += (s.empty() ? "" : ", builtin:") + x;
        return s;
      }() + ")");
  } else if (check_files) {
    check_file(rd, scene, src, child(key, "source"), m.source);
  }
  // A format's own conventions first (BRL-CAD: millimetres, +z up), then what the file says.
  if (!is_builtin(m.source)) m.import = import_defaults_for(m.source);
  if (const YAML::Node o = n["object"]) {
    if (!is_brlcad_database(m.source))
      rd.fail(child(key, "object"), o, "'object' names an object of a BRL-CAD database (.asc); this source is not one");
    m.import.object = rd.string(o, child(key, "object"));
  }
  for (const auto& [name, field] : {std::pair{"tolerance_object_relative", &ImportOptions::brlcad_tolerance_object_relative},
                                    std::pair{"tolerance_relative", &ImportOptions::brlcad_tolerance_relative},
                                    std::pair{"tolerance_absolute_mm", &ImportOptions::brlcad_tolerance_absolute_mm},
                                    std::pair{"tolerance_normal_deg", &ImportOptions::brlcad_tolerance_normal_deg}}) {
    const YAML::Node v = n[name];
    if (!v) continue;
    if (!is_brlcad_database(m.source))
      rd.fail(child(key, name), v, std::string("'") + name + "' is a BRL-CAD database's (.asc) tessellation; this source is not one");
    m.import.*field = rd.non_negative(v, child(key, name));
  }
  if (m.import.brlcad_tolerance_object_relative == 0 && m.import.brlcad_tolerance_relative == 0 &&
      m.import.brlcad_tolerance_absolute_mm == 0 && m.import.brlcad_tolerance_normal_deg == 0)
    rd.fail(child(key, "tolerance_object_relative"), n,
            "no tessellation tolerance left: one of tolerance_object_relative, tolerance_relative, "
            "tolerance_absolute_mm, tolerance_normal_deg must be > 0");
  const auto axis = [&](const char* name, Axis fallback) {
    const YAML::Node a = n[name];
    if (!a) return fallback;
    const std::string s = rd.string(a, child(key, name));
    const auto v = axis_from_string(s);
    if (!v) rd.fail(child(key, name), a, "unknown axis '" + s + "' (allowed: +x, -x, +y, -y, +z, -z)");
    return *v;
  };
  m.import.up = axis("up", m.import.up);
  m.import.forward = axis("forward", m.import.forward);
  // Axes are enumerated in +/- pairs, so equal halves mean the same or opposite axis.
  if (static_cast<int>(m.import.up) / 2 == static_cast<int>(m.import.forward) / 2)
    rd.fail(child(key, "forward"), n["forward"] ? n["forward"] : n,
            std::string("forward (") + to_string(m.import.forward) + ") must be perpendicular to up (" +
                to_string(m.import.up) + ")");
  if (const YAML::Node v = n["metres_per_unit"]) m.import.metres_per_unit = rd.positive(v, child(key, "metres_per_unit"));
  if (const YAML::Node v = n["merge_angle_deg"]) m.import.merge_angle_deg = rd.non_negative(v, child(key, "merge_angle_deg"));
  if (const YAML::Node v = n["coplanar_tolerance_m"])
    m.import.coplanar_tolerance_m = rd.non_negative(v, child(key, "coplanar_tolerance_m"));
  if (const YAML::Node v = n["weld_tolerance_m"]) m.import.weld_tolerance_m = rd.non_negative(v, child(key, "weld_tolerance_m"));
  if (const YAML::Node v = n["fit_size_m"]) {
    if (is_builtin(m.source) || is_brlcad_database(m.source))
      rd.fail(child(key, "fit_size_m"), v, "fits a mesh file to a box; this source is not a mesh file");
    const auto size = rd.numbers(v, child(key, "fit_size_m"), 3, "[length, height, width] (metres)");
    for (std::size_t i = 0; i < 3; ++i)
      if (!(size[i] > 0 && size[i] <= kMaxFitSizeM))
        rd.fail(index(child(key, "fit_size_m"), i), v[i], "must be in (0, 1000] metres");
    m.import.fit_size_m = Eigen::Vector3d(size[0], size[1], size[2]);
  }
  // Version 1 files were written when every mesh was moved to its bounding box centre.
  m.import.recentre = version < 2;
  if (const YAML::Node v = n["origin"]) {
    const std::string s = rd.string(v, child(key, "origin"));
    if (s == "file") m.import.recentre = false;
    else if (s == "bbox_centre") m.import.recentre = true;
    else rd.fail(child(key, "origin"), v, "unknown value '" + s + "' (allowed: file, bbox_centre)");
  }
  if (const YAML::Node p = n["world_from_model"]) m.world_from_model = rd.pose(p, child(key, "world_from_model"));
  return m;
}

GroundTruth parse_truth(const Reader& rd, const Scene& scene, const YAML::Node& n) {
  const std::string key = "truth";
  rd.check_keys(n, key, {"platform_from_world", "sensor_from_platform", "world_from_model"});
  GroundTruth t;
  t.platform_from_world = rd.pose(rd.required(n, key, "platform_from_world"), child(key, "platform_from_world"));
  if (const YAML::Node s = n["sensor_from_platform"]) {
    const std::string skey = child(key, "sensor_from_platform");
    rd.expect_map(s, skey);
    for (const auto& kv : s) {
      const std::string name = rd.name(kv.first, skey);
      if (!scene.find_sensor(name)) {
        std::vector<std::string> names;
        for (const auto& e : scene.sensors) names.push_back(e.sensor.name);
        rd.fail(child(skey, name), kv.first, "no sensor called '" + name + "' (sensors: " + join(names) + ")");
      }
      if (t.sensor_from_platform.count(name)) rd.fail(child(skey, name), kv.first, "sensor '" + name + "' appears twice");
      t.sensor_from_platform[name] = rd.pose(kv.second, child(skey, name));
    }
  }
  if (const YAML::Node w = n["world_from_model"]) {
    const std::string wkey = child(key, "world_from_model");
    rd.expect_sequence(w, wkey);
    if (w.size() != scene.models.size())
      rd.fail(wkey, w, "has " + std::to_string(w.size()) + " poses but the scene has " +
                           std::to_string(scene.models.size()) + " models (give one per model, in order)");
    for (std::size_t i = 0; i < w.size(); ++i) t.world_from_model.push_back(rd.pose(w[i], index(wkey, i)));
  }
  return t;
}

MatchRecord parse_match_record(const Reader& rd, const Scene& scene, const YAML::Node& n) {
  const std::string key = "match";
  rd.check_keys(n, key, {"model", "verdict", "reason", "ambiguous_in", "sigma", "terms", "errors"});
  MatchRecord m;
  m.model = rd.name(rd.required(n, key, "model"), child(key, "model"));
  bool known = false;
  for (const ModelEntry& e : scene.models) known = known || e.name == m.model;
  if (!known) rd.fail(child(key, "model"), n["model"], "no model called '" + m.model + "' in models");
  const YAML::Node v = rd.required(n, key, "verdict");
  m.verdict = rd.string(v, child(key, "verdict"));
  if (m.verdict != "matched" && m.verdict != "ambiguous" && m.verdict != "no match")
    rd.fail(child(key, "verdict"), v, "unknown verdict '" + m.verdict + "' (allowed: matched, ambiguous, no match)");
  if (const YAML::Node r = n["reason"]) m.reason = rd.string(r, child(key, "reason"));
  if (const YAML::Node a = n["ambiguous_in"]) {
    rd.expect_sequence(a, child(key, "ambiguous_in"));
    for (std::size_t i = 0; i < a.size(); ++i) m.ambiguous_in.push_back(rd.name(a[i], index(child(key, "ambiguous_in"), i)));
  }
  const auto numbers_by_name = [&](const char* name, std::map<std::string, double>& out) {
    const YAML::Node t = n[name];
    if (!t) return;
    const std::string k = child(key, name);
    rd.expect_map(t, k);
    for (const auto& kv : t) {
      const std::string entry = rd.name(kv.first, k);
      if (out.count(entry)) rd.fail(child(k, entry), kv.first, "'" + entry + "' appears twice");
      out[entry] = rd.number(kv.second, child(k, entry));
    }
  };
  numbers_by_name("sigma", m.sigma);
  numbers_by_name("terms", m.terms);
  numbers_by_name("errors", m.errors);
  return m;
}

// Counts the documents of a YAML text, stopping at two: yaml-cpp 0.7's LoadAll never
// returns on a stray top-level ',' (its parser reports an endless run of empty
// documents), so the documents are counted with the event parser, bounded.
class DocumentCounter : public YAML::EventHandler {
 public:
  int documents = 0;
  YAML::Mark second;
  void OnDocumentStart(const YAML::Mark& m) override {
    if (++documents == 2) second = m;
  }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
  void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t, const std::string&) override {}
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {}
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {}
  void OnMapEnd() override {}
};

// One YAML document's root map (InputError for syntax errors, several documents, none).
YAML::Node yaml_root(const Reader& rd, const std::string& text, const std::string& path) {
  YAML::Node root;
  try {
    std::istringstream in(text);
    YAML::Parser parser(in);
    DocumentCounter counter;
    for (int i = 0; i < 2 && parser.HandleNextDocument(counter); ++i) {
    }
    if (counter.documents > 1)
      throw InputError(path, "line " + std::to_string(counter.second.line + 1),
                       "holds more than one YAML document ('---', or a stray ',' at the top level); the file holds one");
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError(path, "line " + std::to_string(e.mark.line + 1), "YAML syntax error: " + e.msg);
  }
  if (!root.IsDefined() || root.IsNull()) throw InputError(path, "is empty (no YAML content)");
  rd.expect_map(root, "");
  return root;
}

Scene parse(const std::string& text, const std::string& path, bool check_files) {
  const Reader rd(path);
  const YAML::Node root = yaml_root(rd, text, path);

  // The version first: a newer file may use keys this reader does not know.
  const YAML::Node version = root["modelview_scene"];
  if (!version)
    rd.fail("modelview_scene", root,
            "missing required key 'modelview_scene' (the format version; this program reads version " +
                std::to_string(kSceneFormatVersion) + ")");
  const int v = rd.integer(version, "modelview_scene");
  if (v < 1 || v > kSceneFormatVersion)
    rd.fail("modelview_scene", version,
            "unsupported version " + std::to_string(v) + " (this program reads versions 1 to " +
                std::to_string(kSceneFormatVersion) + ")");
  rd.check_keys(root, "", {"modelview_scene", "rig", "sensors", "models", "truth", "match"});

  Scene scene;
  scene.path = path;
  const YAML::Node rig = rd.required(root, "", "rig");
  rd.check_keys(rig, "rig", {"mode", "platform_from_world"});
  if (const YAML::Node m = rig["mode"])
    scene.rig_mode = rd.choice<RigMode>(m, "rig.mode", rig_mode_from_string, {RigMode::constrained, RigMode::full});
  scene.platform_from_world = rd.pose(rd.required(rig, "rig", "platform_from_world"), "rig.platform_from_world");

  const YAML::Node sensors = rd.required(root, "", "sensors");
  rd.expect_sequence(sensors, "sensors");
  if (sensors.size() == 0) rd.fail("sensors", sensors, "must list at least one sensor");
  for (std::size_t i = 0; i < sensors.size(); ++i) {
    SensorEntry s = parse_sensor(rd, scene, sensors[i], index("sensors", i), check_files);
    if (const auto j = scene.find_sensor(s.sensor.name))
      rd.fail(index("sensors", i) + ".name", sensors[i]["name"],
              "duplicate sensor name '" + s.sensor.name + "' (also sensors[" + std::to_string(*j) + "])");
    scene.sensors.push_back(std::move(s));
  }

  if (const YAML::Node models = root["models"]) {
    if (!models.IsNull()) {
      rd.expect_sequence(models, "models");
      for (std::size_t i = 0; i < models.size(); ++i) {
        ModelEntry m = parse_model(rd, scene, models[i], index("models", i), check_files, v);
        for (std::size_t j = 0; j < scene.models.size(); ++j)
          if (scene.models[j].name == m.name)
            rd.fail(index("models", i) + ".name", models[i]["name"],
                    "duplicate model name '" + m.name + "' (also models[" + std::to_string(j) + "])");
        scene.models.push_back(std::move(m));
      }
    }
  }
  if (const YAML::Node truth = root["truth"]) scene.truth = parse_truth(rd, scene, truth);
  if (const YAML::Node match = root["match"]) scene.match = parse_match_record(rd, scene, match);

  (void)scene.rig();  // the rig's own constraints (constrained-mode mountings)
  return scene;
}

// ---- writing ----

bool plain_safe(const std::string& s) {
  if (s.empty() || parse_double(s)) return false;
  static const std::set<std::string> reserved = {"true", "false", "yes", "no", "on", "off", "null", "~", "y", "n"};
  std::string lower = s;
  std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return std::tolower(c); });
  if (reserved.count(lower)) return false;
  if (!(std::isalnum(static_cast<unsigned char>(s[0])) || s[0] == '_' || s[0] == '.' || s[0] == '/')) return false;
  if (s.back() == ':') return false;
  return std::all_of(s.begin(), s.end(), [](unsigned char c) {
    return std::isalnum(c) || c == '_' || c == '-' || c == '.' || c == '/' || c == ':' || c == '+';
  });
}

std::string quoted(const std::string& s) {
  if (plain_safe(s)) return s;
  std::string out = "\"";
  for (unsigned char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += static_cast<char>(c);
    } else if (c < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", c);
      out += buf;
    } else {
      out += static_cast<char>(c);
    }
  }
  return out + "\"";
}

std::string list(std::initializer_list<double> v) {
  std::string s = "[";
  for (double x : v) s += (s.size() > 1 ? ", " : "") + number_text(x);
  return s + "]";
}

std::string degrees_text(double rad) {
  char buf[32];
  const double deg = rad / kDeg;
  std::snprintf(buf, sizeof buf, "%.6g", std::abs(deg) < 5e-7 ? 0.0 : deg);  // no "-0"
  return buf;
}

// The two lines of a pose: `first` starts the translation line (an indent, or an
// indent and "- " for a list item), `rest` indents the rotation line.
void write_pose_lines(std::string& out, const std::string& first, const std::string& rest, const Rigid3& p) {
  const Eigen::Quaterniond& q = p.rotation;
  const Eigen::Vector3d hpr = heading_pitch_roll_from_rotation(q);
  out += first + "translation: " + list({p.translation.x(), p.translation.y(), p.translation.z()}) + "\n";
  out += rest + "rotation: {quaternion_wxyz: " + list({q.w(), q.x(), q.y(), q.z()}) + "}  # heading, pitch, roll: " +
         degrees_text(hpr.x()) + ", " + degrees_text(hpr.y()) + ", " + degrees_text(hpr.z()) + " deg\n";
}

// A pose as the mapping value of `name`, indented by `indent`.
void write_pose(std::string& out, const std::string& indent, const std::string& name, const Rigid3& p) {
  const Eigen::Quaterniond& q = p.rotation;
  if (q.w() == 1 && q.x() == 0 && q.y() == 0 && q.z() == 0) {  // exactly no rotation: one short line
    out += indent + name + ": {translation: " + list({p.translation.x(), p.translation.y(), p.translation.z()}) + "}\n";
    return;
  }
  out += indent + name + ":\n";
  write_pose_lines(out, indent + "  ", indent + "  ", p);
}

void write_lidar(std::string& out, const SpinningLidar& l) {
  constexpr double kDeg = std::numbers::pi / 180;
  out += "    lidar:\n";
  out += "      beam_elevations_deg: [";
  for (std::size_t i = 0; i < l.beam_elevation_rad.size(); ++i)
    out += (i ? ", " : "") + number_text(l.beam_elevation_rad[i] / kDeg);
  out += "]\n";
  out += "      columns: " + std::to_string(l.azimuth_count) + "\n";
  out += "      azimuth_start_deg: " + number_text(l.azimuth_start_rad / kDeg) + "\n";
  out += "      azimuth_step_deg: " + number_text(l.azimuth_step_rad / kDeg) + "\n";
  out += std::string("      clockwise: ") + (l.clockwise ? "true" : "false") + "\n";
  out += "      max_range_m: " + number_text(l.max_range_m) + "\n";
}

void write_sensor(std::string& out, const SensorEntry& e) {
  const RigSensor& s = e.sensor;
  out += "  - name: " + quoted(s.name) + "\n";
  out += std::string("    kind: ") + to_string(s.kind) + "\n";
  const SpinningLidar* l = std::get_if<SpinningLidar>(&s.model);
  const UnorderedPoints* u = std::get_if<UnorderedPoints>(&s.model);
  if (l || u) {
    if (l) write_lidar(out, *l);
    else
      out += "    points:\n      resolution_deg: " + number_text(u->resolution_rad * 180 / std::numbers::pi) +
             "\n      max_range_m: " + number_text(u->max_range_m) + "\n";
    write_pose(out, "    ", "sensor_from_platform", s.sensor_from_platform);
    if (!e.data_file.empty()) out += "    data: " + quoted(e.data_file) + "\n";
    return;
  }
  const Pinhole& k = s.pinhole();
  if (k.distortion.is_zero()) {
    // One line per sensor, like a row of the paper's Table 1.
    out += "    intrinsics: {su: " + number_text(k.su) + ", sv: " + number_text(k.sv) + ", tu: " + number_text(k.tu) +
           ", tv: " + number_text(k.tv) + ", width: " + std::to_string(k.width) +
           ", height: " + std::to_string(k.height) + "}\n";
  } else {
    const Distortion& d = k.distortion;
    out += "    intrinsics:\n";
    out += "      su: " + number_text(k.su) + "\n";
    out += "      sv: " + number_text(k.sv) + "\n";
    out += "      tu: " + number_text(k.tu) + "\n";
    out += "      tv: " + number_text(k.tv) + "\n";
    out += "      width: " + std::to_string(k.width) + "\n";
    out += "      height: " + std::to_string(k.height) + "\n";
    out += "      distortion: {k1: " + number_text(d.k1) + ", k2: " + number_text(d.k2) + ", p1: " + number_text(d.p1) +
           ", p2: " + number_text(d.p2) + ", k3: " + number_text(d.k3) + "}\n";
  }
  write_pose(out, "    ", "sensor_from_platform", s.sensor_from_platform);
  if (!e.data_file.empty()) out += "    data: " + quoted(e.data_file) + "\n";
  if (s.kind == SensorKind::range) {
    const RangeUnits& u = e.range_units;
    out += "    range_units:\n";
    out += std::string("      encoding: ") +
           (u.encoding == RangeUnits::Encoding::raw_counts ? "raw_counts" : "millimetres") + "\n";
    // Feet when that reads back exactly (the paper's 1074 ft), metres otherwise.
    const std::string ft = number_text(u.max_range_m / fort_carson::kMetresPerFoot);
    if (parse_double(ft).value_or(0) * fort_carson::kMetresPerFoot == u.max_range_m)
      out += "      max_range_ft: " + ft + "\n";
    else
      out += "      max_range_m: " + number_text(u.max_range_m) + "\n";
    out += "      max_raw: " + std::to_string(u.max_raw) + "\n";
  }
}

void write_model(std::string& out, const ModelEntry& m) {
  const ImportOptions defaults;
  const bool file = !is_builtin(m.source);
  out += "  - name: " + quoted(m.name) + "\n";
  out += "    source: " + quoted(m.source) + "\n";
  // A number written only when it differs from the default (or `always`).
  const auto number_key = [&](const char* key, double ImportOptions::*field, bool always = false) {
    if (always || m.import.*field != defaults.*field)
      out += std::string("    ") + key + ": " + number_text(m.import.*field) + "\n";
  };
  if (!m.import.object.empty()) out += "    object: " + quoted(m.import.object) + "\n";
  number_key("tolerance_object_relative", &ImportOptions::brlcad_tolerance_object_relative);
  number_key("tolerance_relative", &ImportOptions::brlcad_tolerance_relative);
  number_key("tolerance_absolute_mm", &ImportOptions::brlcad_tolerance_absolute_mm);
  number_key("tolerance_normal_deg", &ImportOptions::brlcad_tolerance_normal_deg);
  // Axes and units matter for files; built-in models carry them only when changed.
  if (file || m.import.up != defaults.up) out += std::string("    up: \"") + to_string(m.import.up) + "\"\n";
  if (file || m.import.forward != defaults.forward)
    out += std::string("    forward: \"") + to_string(m.import.forward) + "\"\n";
  number_key("metres_per_unit", &ImportOptions::metres_per_unit, file);
  number_key("merge_angle_deg", &ImportOptions::merge_angle_deg);
  number_key("coplanar_tolerance_m", &ImportOptions::coplanar_tolerance_m);
  number_key("weld_tolerance_m", &ImportOptions::weld_tolerance_m);
  if (m.import.fit_size_m)
    out += "    fit_size_m: [" + number_text(m.import.fit_size_m->x()) + ", " + number_text(m.import.fit_size_m->y()) + ", " +
           number_text(m.import.fit_size_m->z()) + "]\n";
  // Always said for files: which model frame world_from_model refers to.
  if (file) out += std::string("    origin: ") + (m.import.recentre ? "bbox_centre" : "file") + "\n";
  write_pose(out, "    ", "world_from_model", m.world_from_model);
}

fs::path folder_of(const std::string& scene_path) {
  if (scene_path.empty()) return fs::current_path();
  return fs::absolute(fs::path(scene_path)).parent_path().lexically_normal();
}

std::string rebased(const std::string& relative, const fs::path& from_dir, const fs::path& to_dir) {
  if (relative.empty() || fs::path(relative).is_absolute()) return relative;
  const fs::path target = (from_dir / relative).lexically_normal();
  const fs::path r = target.lexically_relative(to_dir);
  return r.empty() ? target.string() : r.string();
}

}  // namespace

// ---- Scene ----

void Scene::set_rig(const Rig& rig) {
  const std::string file = path.empty() ? "<scene>" : path;
  if (rig.sensors().size() != sensors.size())
    throw InputError(file, "sensors", "the rig has " + std::to_string(rig.sensors().size()) + " sensors, the scene " +
                                          std::to_string(sensors.size()));
  for (std::size_t i = 0; i < sensors.size(); ++i)
    if (rig.sensor(i).name != sensors[i].sensor.name)
      throw InputError(file, "sensors[" + std::to_string(i) + "]",
                       "the rig's sensor is '" + rig.sensor(i).name + "', the scene's '" + sensors[i].sensor.name + "'");
  platform_from_world = rig.platform_from_world();
  for (std::size_t i = 0; i < sensors.size(); ++i) {
    sensors[i].sensor.sensor_from_platform = rig.sensor(i).sensor_from_platform;
    sensors[i].sensor.model = rig.sensor(i).model;
  }
}

Rig Scene::rig() const {
  const std::string file = path.empty() ? "<scene>" : path;
  Rig rig(rig_mode);
  try {
    for (const SensorEntry& s : sensors) rig.add_sensor(s.sensor);
  } catch (const InputError& e) {
    rethrow_rig_error(e, file, sensors);
  }
  if (!platform_from_world.is_finite()) throw InputError(file, "rig.platform_from_world", "transform is not finite");
  rig.set_platform_from_world(platform_from_world);
  return rig;
}

std::string Scene::resolve(const std::string& relative) const {
  if (relative.empty() || fs::path(relative).is_absolute()) return relative;
  const fs::path dir = fs::path(path).parent_path();
  return dir.empty() ? relative : (dir / relative).string();
}

std::optional<std::size_t> Scene::find_sensor(std::string_view name) const {
  for (std::size_t i = 0; i < sensors.size(); ++i)
    if (sensors[i].sensor.name == name) return i;
  return std::nullopt;
}

std::vector<std::string> Scene::input_files() const {
  std::vector<std::string> files;
  if (!path.empty()) files.push_back(path);
  for (const SensorEntry& s : sensors)
    if (!s.data_file.empty()) files.push_back(resolve(s.data_file));
  for (const ModelEntry& m : models)
    if (!is_builtin(m.source)) files.push_back(resolve(m.source));
  return files;
}

Scene parse_scene(const std::string& yaml_text, const std::string& path_for_messages) {
  return parse(yaml_text, path_for_messages, false);
}

Scene load_scene(const std::string& path) { return parse(read_file(path, kMaxSceneFileBytes), path, true); }

std::vector<ModelEntry> load_model_library(const std::string& path) {
  const Reader rd(path);
  const YAML::Node root = yaml_root(rd, read_file(path, kMaxSceneFileBytes), path);
  const YAML::Node version = root["modelview_models"];
  if (!version) rd.fail("modelview_models", root, "missing required key 'modelview_models' (the format version, 1)");
  if (rd.integer(version, "modelview_models") != 1) rd.fail("modelview_models", version, "unsupported version (this program reads 1)");
  rd.check_keys(root, "", {"modelview_models", "models"});
  const YAML::Node models = rd.required(root, "", "models");
  rd.expect_sequence(models, "models");
  Scene folder;  // sources resolve against the library's folder
  folder.path = path;
  std::vector<ModelEntry> out;
  for (std::size_t i = 0; i < models.size(); ++i) {
    ModelEntry m = parse_model(rd, folder, models[i], index("models", i), true, kSceneFormatVersion);
    for (const ModelEntry& e : out)
      if (e.name == m.name) rd.fail(index("models", i) + ".name", models[i]["name"], "duplicate model name '" + m.name + "'");
    if (!is_builtin(m.source)) m.source = fs::absolute(folder.resolve(m.source)).lexically_normal().string();
    out.push_back(std::move(m));
  }
  return out;
}

void write_match_record(std::string& out, const MatchRecord& m) {
  out += "# What the match found (docs/scene-format.md, \"Match results\"); sigmas in metres, degrees, pixels.\n";
  out += "match:\n";
  out += "  model: " + quoted(m.model) + "\n";
  out += "  verdict: " + quoted(m.verdict) + "\n";
  if (!m.reason.empty()) out += "  reason: " + quoted(m.reason) + "\n";
  if (!m.ambiguous_in.empty()) {
    out += "  ambiguous_in: [";
    for (std::size_t i = 0; i < m.ambiguous_in.size(); ++i) out += (i ? ", " : "") + quoted(m.ambiguous_in[i]);
    out += "]\n";
  }
  const auto by_name = [&](const char* name, const std::map<std::string, double>& values) {
    if (values.empty()) return;
    out += std::string("  ") + name + ":\n";
    for (const auto& [k, v] : values) out += "    " + quoted(k) + ": " + number_text(v) + "\n";
  };
  by_name("sigma", m.sigma);
  by_name("terms", m.terms);
  by_name("errors", m.errors);
}

std::string to_yaml(const Scene& scene) {
  std::string out;
  out += "# ModelView scene; the format is described in docs/scene-format.md.\n";
  out += "# Frames: world = model frame (+y up, metres); sensor frames +Z optical axis, +X right, +Y down.\n";
  out += "modelview_scene: " + std::to_string(kSceneFormatVersion) + "\n";
  out += "rig:\n";
  out += std::string("  mode: ") + to_string(scene.rig_mode) + "\n";
  write_pose(out, "  ", "platform_from_world", scene.platform_from_world);
  out += "sensors:\n";
  for (const SensorEntry& s : scene.sensors) write_sensor(out, s);
  out += scene.models.empty() ? "models: []\n" : "models:\n";
  for (const ModelEntry& m : scene.models) write_model(out, m);
  if (scene.truth) {
    const GroundTruth& t = *scene.truth;
    out += "truth:\n";
    write_pose(out, "  ", "platform_from_world", t.platform_from_world);
    if (!t.sensor_from_platform.empty()) {
      out += "  sensor_from_platform:\n";
      for (const auto& [name, pose] : t.sensor_from_platform) write_pose(out, "    ", quoted(name), pose);
    }
    if (!t.world_from_model.empty()) {
      out += "  world_from_model:\n";
      for (const Rigid3& p : t.world_from_model) write_pose_lines(out, "    - ", "      ", p);
    }
  }
  if (scene.match) write_match_record(out, *scene.match);
  return out;
}

void save_scene(const Scene& scene, const std::string& path) {
  Scene out = scene;
  const fs::path from = folder_of(scene.path), to = folder_of(path);
  if (from != to) {
    for (SensorEntry& s : out.sensors) s.data_file = rebased(s.data_file, from, to);
    for (ModelEntry& m : out.models)
      if (!is_builtin(m.source)) m.source = rebased(m.source, from, to);
  }
  write_file_atomically(path, to_yaml(out));
}

Scene default_scene() {
  Scene s;
  const Rig rig = fort_carson_rig();
  s.rig_mode = rig.mode();
  for (const RigSensor& r : rig.sensors()) s.sensors.push_back({r, "", RangeUnits{}});
  s.platform_from_world = standoff_platform_from_world(100.0, 30.0 * kDeg, 5.0 * kDeg);
  s.models.push_back({"apc", "builtin:apc", ImportOptions{}, Rigid3::identity()});
  return s;
}

std::vector<std::string> preset_scene_names() { return {"fort-carson"}; }

Scene preset_scene(std::string_view name) {
  if (name == "fort-carson") return default_scene();
  throw InputError("<preset>", "unknown preset '" + std::string(name) + "' (known: " + join(preset_scene_names()) + ")");
}

SceneData load_scene_data(const Scene& scene) {
  const std::string file = scene.path.empty() ? "<scene>" : scene.path;
  SceneData data;
  for (std::size_t i = 0; i < scene.models.size(); ++i) {
    const ModelEntry& m = scene.models[i];
    try {
      Model model = is_builtin(m.source) ? builtin_model(std::string_view(m.source).substr(kBuiltinPrefix.size()))
                                         : load_model_file(scene.resolve(m.source), m.import);
      model.name = m.name;
      data.models.push_back(std::move(model));
    } catch (const InputError& e) {
      throw InputError(file, index("models", i) + ".source", e.what());
    }
  }
  for (std::size_t i = 0; i < scene.sensors.size(); ++i) {
    const SensorEntry& s = scene.sensors[i];
    if (s.data_file.empty()) continue;
    try {
      if (!s.sensor.is_pinhole()) {
        data.clouds.emplace(s.sensor.name, read_point_cloud(scene.resolve(s.data_file)));
        continue;
      }
      const Pinhole& k = s.sensor.pinhole();
      if (s.sensor.kind == SensorKind::range)
        data.ranges.emplace(s.sensor.name, load_range_image(scene.resolve(s.data_file), s.range_units, k.width, k.height));
      else
        data.images.emplace(s.sensor.name, load_image(scene.resolve(s.data_file), s.sensor.kind, k.width, k.height));
    } catch (const InputError& e) {
      throw InputError(file, index("sensors", i) + ".data", e.what());
    }
  }
  return data;
}

}  // namespace mv
