#include "io/ms2_scene.h"

#include <Eigen/Geometry>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <vector>

#include "geometry/error.h"
#include "geometry/file_io.h"
#include "geometry/text_words.h"
#include "io/box_models.h"
#include "io/frames.h"
#include "sensor/image.h"

namespace mv {
namespace fs = std::filesystem;

namespace {

constexpr std::size_t kMaxBlocks = 256;
constexpr std::size_t kMaxDim = 16;

bool is_identifier(std::string_view s) {
  if (s.empty() || std::isdigit(static_cast<unsigned char>(s[0]))) return false;
  for (char c : s)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_') return false;
  return true;
}

// One matrix in NumPy's print, accumulated line by line.
struct MatrixText {
  std::string key;
  int depth = 0;
  std::vector<std::vector<double>> rows;
  std::vector<double> row;
  bool open() const { return !key.empty(); }
};

// Reads the brackets and numbers of one trimmed line into `m`; true when its matrix
// closed.
bool read_matrix_line(std::string_view line, MatrixText& m, const std::string& name, int line_no) {
  const std::string where = "line " + std::to_string(line_no);
  std::size_t i = 0;
  while (i < line.size()) {
    const char c = line[i];
    if (c == '[') {
      if (++m.depth > 2) throw InputError(name, where, "brackets nested deeper than a matrix's");
      ++i;
    } else if (c == ']') {
      if (m.depth == 0) throw InputError(name, where, "a ']' without its '['");
      if (m.depth == 2 || m.rows.empty()) {  // a row closes (or a 1-D array: one row)
        if (m.depth == 2 || !m.row.empty()) m.rows.push_back(std::move(m.row));
        m.row.clear();
        if (m.rows.size() > kMaxDim) throw InputError(name, "<" + m.key + ">", "more than 16 rows");
      }
      ++i;
      if (--m.depth == 0) {
        if (i < line.size()) throw InputError(name, where, "text after the matrix's closing ']'");
        return true;
      }
    } else if (std::isspace(static_cast<unsigned char>(c)) || c == ',') {
      ++i;
    } else {
      if (m.depth == 0) throw InputError(name, where, "a number outside the matrix's brackets");
      std::size_t end = i;
      while (end < line.size() && !std::isspace(static_cast<unsigned char>(line[end])) && line[end] != ']' &&
             line[end] != '[' && line[end] != ',')
        ++end;
      double v = 0;
      const auto [ptr, ec] = std::from_chars(line.data() + i, line.data() + end, v);
      if (ec != std::errc() || ptr != line.data() + end)
        throw InputError(name, where, "'" + std::string(line.substr(i, end - i)) + "' is not a number");
      if (!std::isfinite(v)) throw InputError(name, "<" + m.key + ">", "values must be finite");
      m.row.push_back(v);
      if (m.row.size() > kMaxDim) throw InputError(name, "<" + m.key + ">", "more than 16 columns");
      i = end;
    }
  }
  return false;
}

Eigen::MatrixXd to_matrix(const MatrixText& m, const std::string& name) {
  if (m.rows.empty() || m.rows[0].empty()) throw InputError(name, "<" + m.key + ">", "an empty matrix");
  Eigen::MatrixXd out(static_cast<Eigen::Index>(m.rows.size()), static_cast<Eigen::Index>(m.rows[0].size()));
  for (std::size_t r = 0; r < m.rows.size(); ++r) {
    if (m.rows[r].size() != m.rows[0].size()) throw InputError(name, "<" + m.key + ">", "rows of different lengths");
    for (std::size_t c = 0; c < m.rows[r].size(); ++c)
      out(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) = m.rows[r][c];
  }
  return out;
}

}  // namespace

std::map<std::string, Eigen::MatrixXd> parse_ms2_calib(std::string_view text, const std::string& name) {
  std::map<std::string, Eigen::MatrixXd> out;
  MatrixText m;
  bool matrix_started = false;
  int line_no = 0;
  std::size_t at = 0;
  while (at <= text.size()) {
    const std::size_t nl = text.find('\n', at);
    const std::string_view line = text.substr(at, nl == std::string_view::npos ? std::string_view::npos : nl - at);
    at = nl == std::string_view::npos ? text.size() + 1 : nl + 1;
    ++line_no;
    const std::string_view t = trimmed(line);
    if (t.empty()) continue;
    if (m.depth == 0 && t.back() == ':' && t.find('[') == std::string_view::npos) {
      if (m.open()) throw InputError(name, "<" + m.key + ">", "has no matrix");
      const std::string_view key = trimmed(t.substr(0, t.size() - 1));
      if (!is_identifier(key)) throw InputError(name, "line " + std::to_string(line_no), "'" + std::string(key) + "' is not a matrix's name");
      if (out.count(std::string(key))) throw InputError(name, "<" + std::string(key) + ">", "given twice");
      if (out.size() >= kMaxBlocks) throw InputError(name, "line " + std::to_string(line_no), "more than 256 matrices");
      m = MatrixText{};
      m.key = std::string(key);
      matrix_started = false;
      continue;
    }
    if (!m.open()) throw InputError(name, "line " + std::to_string(line_no), "expected a matrix's name ('K_rgbL:') before its values");
    if (!matrix_started && t.front() != '[') throw InputError(name, "line " + std::to_string(line_no), "a matrix starts with '['");
    matrix_started = true;
    if (read_matrix_line(t, m, name, line_no)) {
      out.emplace(m.key, to_matrix(m, name));
      m = MatrixText{};
    }
  }
  if (m.open()) throw InputError(name, "<" + m.key + ">", matrix_started ? "its matrix is not closed" : "has no matrix");
  return out;
}

namespace {

using Calib = std::map<std::string, Eigen::MatrixXd>;

const Eigen::MatrixXd* find_matrix(const Calib& c, const std::string& key, int rows, int cols, const std::string& file) {
  const auto it = c.find(key);
  if (it == c.end()) return nullptr;
  if (it->second.rows() != rows || it->second.cols() != cols)
    throw InputError(file, key, "expected " + std::to_string(rows) + "x" + std::to_string(cols) + ", got " +
                                    std::to_string(it->second.rows()) + "x" + std::to_string(it->second.cols()));
  return &it->second;
}

const Eigen::MatrixXd& need_matrix(const Calib& c, const std::string& key, int rows, int cols, const std::string& file) {
  const Eigen::MatrixXd* m = find_matrix(c, key, rows, cols, file);
  if (!m) throw InputError(file, key, "missing from the calibration");
  return *m;
}

// x_to = R x_from + T, T in millimetres; an absent pair is the identity when optional.
Rigid3 extrinsic(const Calib& c, const std::string& r_key, const std::string& t_key, bool optional, const std::string& file) {
  const Eigen::MatrixXd* r = find_matrix(c, r_key, 3, 3, file);
  const Eigen::MatrixXd* t = find_matrix(c, t_key, 3, 1, file);
  if (!r && !t && optional) return Rigid3();
  if (!r) need_matrix(c, r_key, 3, 3, file);
  if (!t) need_matrix(c, t_key, 3, 1, file);
  // The dump prints 8 digits: rotations are orthonormal to ~1e-7.
  return checked_rigid(*r, Eigen::Vector3d(*t) / 1000.0, 1e-5, file, r_key);
}

Pinhole pinhole_of(const Eigen::MatrixXd& k, int width, int height, const std::string& file, const std::string& key) {
  if (std::abs(k(0, 1)) > 1e-9 || std::abs(k(1, 0)) > 1e-9 || std::abs(k(2, 0)) > 1e-9 || std::abs(k(2, 1)) > 1e-9 ||
      std::abs(k(2, 2) - 1) > 1e-9)
    throw InputError(file, key, "is not a camera matrix [fx 0 cx; 0 fy cy; 0 0 1]");
  Pinhole p;
  p.su = k(0, 0), p.sv = k(1, 1), p.tu = k(0, 2), p.tv = k(1, 2);
  p.width = width, p.height = height;
  validate(p, file, key);
  return p;
}

// The left NIR camera's axes (+x right, +y down, +z forward) as forward-left-up.
Rigid3 forward_left_up_from_camera() {
  Eigen::Matrix3d r;
  r << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  return Rigid3(Eigen::Quaterniond(r), Eigen::Vector3d::Zero());
}

}  // namespace

Scene import_ms2_frame(const Ms2Frame& f, const std::string& scene_path, Ms2ImportReport* report) {
  Ms2ImportReport local;
  Ms2ImportReport& r = report ? *report : local;
  r = {};
  require_frame_id(f.frame);
  if (f.side != "left" && f.side != "right")
    throw InputError("<command line>", "--side", "is left or right, got '" + f.side + "'");
  const std::string s = f.side == "left" ? "L" : "R";
  const fs::path dir = fs::path(f.dir) / f.side;
  const std::string rgb = (dir / (f.frame + "_rgb.png")).string(), thr = (dir / (f.frame + "_thr.png")).string();
  require_readable_file(rgb);
  require_readable_file(thr);
  require_not_an_input(scene_path, {rgb, thr, f.calib});
  const Calib c = parse_ms2_calib(read_file(f.calib, 1 << 20), f.calib);

  const cv::Mat color_image = read_image_file(rgb), thermal_image = read_image_file(thr);
  r.color_width = color_image.cols, r.color_height = color_image.rows;
  r.thermal_width = thermal_image.cols, r.thermal_height = thermal_image.rows;
  const Rigid3 color_from_nir =
      extrinsic(c, "R_rgb" + s, "T_rgb" + s, true, f.calib) * extrinsic(c, "R_nir2rgb", "T_nir2rgb", false, f.calib);
  const Rigid3 thermal_from_nir =
      extrinsic(c, "R_thr" + s, "T_thr" + s, true, f.calib) * extrinsic(c, "R_nir2thr", "T_nir2thr", false, f.calib);
  r.thermal_in_color = color_from_nir * thermal_from_nir.inverse().translation;

  Scene scene;
  scene.path = scene_path;
  scene.rig_mode = RigMode::full;
  scene.platform_from_world = (world_from_forward_left_up() * forward_left_up_from_camera()).inverse();
  SensorEntry color;
  color.sensor.name = "color";
  color.sensor.kind = SensorKind::color;
  color.sensor.model = pinhole_of(need_matrix(c, "K_rgb" + s, 3, 3, f.calib), color_image.cols, color_image.rows, f.calib, "K_rgb" + s);
  color.sensor.sensor_from_platform = color_from_nir;
  color.data_file = fs::absolute(rgb).lexically_normal().string();
  SensorEntry thermal;
  thermal.sensor.name = "thermal";
  thermal.sensor.kind = SensorKind::thermal;
  thermal.sensor.model =
      pinhole_of(need_matrix(c, "K_thr" + s, 3, 3, f.calib), thermal_image.cols, thermal_image.rows, f.calib, "K_thr" + s);
  thermal.sensor.sensor_from_platform = thermal_from_nir;
  thermal.data_file = fs::absolute(thr).lexically_normal().string();
  scene.sensors = {color, thermal};
  save_scene(scene, scene_path);
  return scene;
}

}  // namespace mv
