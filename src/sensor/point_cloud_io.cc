#include "sensor/point_cloud_io.h"

#include "model/ply_structure.h"

#include <lzf.h>

#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <optional>
#include <vector>

#include "geometry/error.h"
#include "geometry/file_io.h"
#include "geometry/text_words.h"

namespace mv {

void CloudReadOptions::validate() const {
  if (max_points < 1 || max_points > 500'000'000)
    throw InputError("<options>", "max_points", "must be 1 to 500000000");
}

std::optional<CloudFormat> cloud_format_of(const std::string& path) {
  const auto ends = [&](std::string_view suffix) {
    if (path.size() < suffix.size()) return false;
    return std::equal(suffix.rbegin(), suffix.rend(), path.rbegin(),
                      [](char a, char b) { return a == std::tolower(static_cast<unsigned char>(b)); });
  };
  if (ends(".pcd.bin")) return CloudFormat::nuscenes_bin;
  if (ends(".bin")) return CloudFormat::kitti_bin;
  if (ends(".pcd")) return CloudFormat::pcd;
  if (ends(".ply")) return CloudFormat::ply;
  return std::nullopt;
}

namespace {

// Clouds are bigger than models: a 2 GB file holds ~130 M KITTI points, past
// max_points anyway.
constexpr std::uintmax_t kMaxCloudFileBytes = std::uintmax_t{2} << 30;
constexpr std::size_t kMaxHeaderBytes = 64 * 1024;
// A compressed cloud decompresses into one buffer: at most 1 GiB (20 M points of 48
// bytes), however small the file claiming more.
constexpr std::uint32_t kMaxDecompressedBytes = std::uint32_t{1} << 30;

// One PCD field: name, bytes per value, type (I signed, U unsigned, F float), count.
struct PcdField {
  std::string name;
  int size = 4;
  char type = 'F';
  int count = 1;
  std::size_t offset = 0;  // within a binary record (bytes)
};

enum class Role { none, x, y, z, intensity, ring, time };

Role role_of(const std::string& name) {
  if (name == "x") return Role::x;
  if (name == "y") return Role::y;
  if (name == "z") return Role::z;
  if (name == "intensity" || name == "i" || name == "reflectance") return Role::intensity;
  if (name == "ring" || name == "laser_id" || name == "line") return Role::ring;
  if (name == "timestamp" || name == "time" || name == "t") return Role::time;
  return Role::none;
}

struct PcdHeader {
  std::vector<PcdField> fields;
  std::size_t width = 0, height = 1, points = 0;
  bool points_given = false;
  Rigid3 viewpoint;
  std::string data;
  std::size_t data_offset = 0;  // first byte after the DATA line
  std::size_t record_bytes = 0;
  int data_line = 0;
};

template <typename T>
bool parse_number(std::string_view s, T& out) {
  const char* end = s.data() + s.size();
  const auto [p, ec] = std::from_chars(s.data(), end, out);
  return ec == std::errc() && p == end;
}

PcdHeader parse_pcd_header(std::string_view bytes, const std::string& name, const CloudReadOptions& options) {
  PcdHeader h;
  std::size_t pos = 0;
  int line_no = 0;
  std::vector<std::string_view> sizes, types, counts;
  while (true) {
    if (pos >= bytes.size() || pos > kMaxHeaderBytes)
      throw InputError(name, "no DATA line in the first " + std::to_string(kMaxHeaderBytes / 1024) +
                                 " KB: not a PCD file, or its header is cut short");
    std::size_t end = bytes.find('\n', pos);
    if (end == std::string_view::npos) end = bytes.size();
    const std::string_view line = bytes.substr(pos, end - pos);
    pos = end + 1;
    ++line_no;
    const std::string key = "line " + std::to_string(line_no);
    if (line.find('\0') != std::string_view::npos) throw InputError(name, key, "a NUL byte in the header");
    const std::vector<std::string_view> w = words_of(line);
    if (w.empty() || w[0][0] == '#') continue;
    const std::string_view k = w[0];
    const auto count_field = [&](std::size_t& out, const char* what) {
      if (w.size() != 2 || !parse_number(w[1], out))
        throw InputError(name, key, std::string(what) + " needs one whole number, got '" + std::string(line) + "'");
    };
    if (k == "VERSION") {
      continue;
    } else if (k == "FIELDS" || k == "COLUMNS") {
      if (w.size() < 2 || w.size() > 257) throw InputError(name, key, "FIELDS needs 1 to 256 names");
      h.fields.clear();
      for (std::size_t i = 1; i < w.size(); ++i) h.fields.push_back({std::string(w[i])});
    } else if (k == "SIZE") {
      sizes.assign(w.begin() + 1, w.end());
    } else if (k == "TYPE") {
      types.assign(w.begin() + 1, w.end());
    } else if (k == "COUNT") {
      counts.assign(w.begin() + 1, w.end());
    } else if (k == "WIDTH") {
      count_field(h.width, "WIDTH");
    } else if (k == "HEIGHT") {
      count_field(h.height, "HEIGHT");
    } else if (k == "POINTS") {
      count_field(h.points, "POINTS");
      h.points_given = true;
    } else if (k == "VIEWPOINT") {
      double v[7];
      if (w.size() != 8) throw InputError(name, key, "VIEWPOINT needs 7 numbers: tx ty tz qw qx qy qz");
      for (int i = 0; i < 7; ++i)
        if (!parse_number(w[i + 1], v[i]) || !std::isfinite(v[i]))
          throw InputError(name, key, "VIEWPOINT value '" + std::string(w[i + 1]) + "' is not a finite number");
      const Eigen::Quaterniond q(v[3], v[4], v[5], v[6]);
      if (!(q.norm() > 1e-9)) throw InputError(name, key, "VIEWPOINT's quaternion is zero");
      h.viewpoint = Rigid3(q, Eigen::Vector3d(v[0], v[1], v[2]));
      if (const auto problem = pose_problem(h.viewpoint)) throw InputError(name, key, "VIEWPOINT: " + *problem);
    } else if (k == "DATA") {
      if (w.size() != 2) throw InputError(name, key, "DATA needs one of ascii, binary, binary_compressed");
      h.data = std::string(w[1]);
      if (h.data != "ascii" && h.data != "binary" && h.data != "binary_compressed")
        throw InputError(name, key, "DATA '" + h.data + "' is none of ascii, binary, binary_compressed");
      h.data_offset = std::min(pos, bytes.size());
      h.data_line = line_no;
      break;
    } else {
      throw InputError(name, key, "unknown header line '" + std::string(k) + "' (not a PCD file?)");
    }
  }
  const std::string where = "line " + std::to_string(h.data_line);
  if (h.fields.empty()) throw InputError(name, where, "no FIELDS line before DATA");
  const std::size_t n = h.fields.size();
  if (sizes.size() != n) throw InputError(name, where, "SIZE has " + std::to_string(sizes.size()) + " values for " + std::to_string(n) + " fields");
  if (types.size() != n) throw InputError(name, where, "TYPE has " + std::to_string(types.size()) + " values for " + std::to_string(n) + " fields");
  if (!counts.empty() && counts.size() != n)
    throw InputError(name, where, "COUNT has " + std::to_string(counts.size()) + " values for " + std::to_string(n) + " fields");
  for (std::size_t i = 0; i < n; ++i) {
    PcdField& f = h.fields[i];
    if (!parse_number(sizes[i], f.size) || (f.size != 1 && f.size != 2 && f.size != 4 && f.size != 8))
      throw InputError(name, where, "field '" + f.name + "': SIZE must be 1, 2, 4 or 8");
    if (types[i].size() != 1 || (types[i][0] != 'I' && types[i][0] != 'U' && types[i][0] != 'F'))
      throw InputError(name, where, "field '" + f.name + "': TYPE must be I, U or F");
    f.type = types[i][0];
    if (f.type == 'F' && f.size != 4 && f.size != 8)
      throw InputError(name, where, "field '" + f.name + "': a float (F) has SIZE 4 or 8");
    if (!counts.empty() && (!parse_number(counts[i], f.count) || f.count < 1 || f.count > 4096))
      throw InputError(name, where, "field '" + f.name + "': COUNT must be 1 to 4096");
    f.offset = h.record_bytes;
    h.record_bytes += static_cast<std::size_t>(f.size) * f.count;
  }
  for (const char* axis : {"x", "y", "z"})
    if (std::none_of(h.fields.begin(), h.fields.end(), [&](const PcdField& f) { return f.name == axis; }))
      throw InputError(name, where, std::string("no field '") + axis + "': a cloud needs x, y and z");
  if (h.width == 0 || h.height == 0) throw InputError(name, where, "WIDTH and HEIGHT must be >= 1");
  if (h.width > options.max_points || h.height > options.max_points / h.width)
    throw InputError(name, where, "WIDTH x HEIGHT is more than the " + std::to_string(options.max_points) + " point limit");
  if (!h.points_given) h.points = h.width * h.height;
  if (h.points != h.width * h.height)
    throw InputError(name, where, "POINTS " + std::to_string(h.points) + " is not WIDTH x HEIGHT = " +
                                      std::to_string(h.width * h.height));
  return h;
}

// One value of field f at p, as a double.
double value_at(const unsigned char* p, const PcdField& f) {
  switch (f.type) {
    case 'F':
      if (f.size == 4) {
        float v;
        std::memcpy(&v, p, 4);
        return v;
      } else {
        double v;
        std::memcpy(&v, p, 8);
        return v;
      }
    case 'U': {
      std::uint64_t v = 0;
      std::memcpy(&v, p, static_cast<std::size_t>(f.size));  // little-endian host
      return static_cast<double>(v);
    }
    default: {
      std::int64_t v = 0;
      std::memcpy(&v, p, static_cast<std::size_t>(f.size));
      const int shift = 64 - 8 * f.size;  // sign-extend
      return static_cast<double>((v << shift) >> shift);
    }
  }
}

// Collects one point's fields into the cloud (or counts it dropped).
struct CloudBuilder {
  PointCloud cloud;
  std::vector<Role> roles;
  bool has_intensity = false, has_ring = false, has_time = false;

  explicit CloudBuilder(const std::vector<PcdField>& fields, std::size_t points) {
    for (const PcdField& f : fields) {
      const Role r = f.count == 1 ? role_of(f.name) : Role::none;
      roles.push_back(r);
      has_intensity |= r == Role::intensity;
      has_ring |= r == Role::ring;
      has_time |= r == Role::time;
    }
    cloud.points.reserve(points);
    if (has_intensity) cloud.intensity.reserve(points);
    if (has_ring) cloud.ring.reserve(points);
    if (has_time) cloud.time_s.reserve(points);
  }
  // values: one per field (first element of each).
  void add(const double* values) {
    double xyz[3] = {0, 0, 0}, intensity = 0, ring = 0, time = 0;
    for (std::size_t i = 0; i < roles.size(); ++i) switch (roles[i]) {
        case Role::x: xyz[0] = values[i]; break;
        case Role::y: xyz[1] = values[i]; break;
        case Role::z: xyz[2] = values[i]; break;
        case Role::intensity: intensity = values[i]; break;
        case Role::ring: ring = values[i]; break;
        case Role::time: time = values[i]; break;
        case Role::none: break;
      }
    // float's range: a finite double past it would become infinite
    const auto finite = [](double v) { return std::isfinite(v) && std::abs(v) < 1e30; };
    if (!finite(xyz[0]) || !finite(xyz[1]) || !finite(xyz[2])) {
      ++cloud.dropped_non_finite;
      return;
    }
    cloud.points.emplace_back(static_cast<float>(xyz[0]), static_cast<float>(xyz[1]), static_cast<float>(xyz[2]));
    if (has_intensity) cloud.intensity.push_back(finite(intensity) ? static_cast<float>(intensity) : 0.0f);
    if (has_ring) cloud.ring.push_back(std::isfinite(ring) && std::abs(ring) < 1e9 ? static_cast<int>(ring) : -1);
    if (has_time) cloud.time_s.push_back(std::isfinite(time) ? time : 0.0);
  }
};

PointCloud read_ascii(std::string_view data, const PcdHeader& h, const std::string& name) {
  // Every point needs at least one character and a separator per value.
  std::size_t values_per_point = 0;
  for (const PcdField& f : h.fields) values_per_point += static_cast<std::size_t>(f.count);
  if (data.size() / 2 / values_per_point < h.points)
    throw InputError(name, "the file is too short for its " + std::to_string(h.points) + " ascii points");
  CloudBuilder b(h.fields, h.points);
  std::vector<double> first(h.fields.size());
  std::size_t pos = 0;
  std::size_t point = 0;
  int line_no = h.data_line;
  while (point < h.points) {
    if (pos >= data.size())
      throw InputError(name, "line " + std::to_string(line_no + 1),
                       "the file ends after " + std::to_string(point) + " of its " + std::to_string(h.points) + " points");
    std::size_t end = data.find('\n', pos);
    if (end == std::string_view::npos) end = data.size();
    const std::string_view line = data.substr(pos, end - pos);
    pos = end + 1;
    ++line_no;
    const std::vector<std::string_view> w = words_of(line);
    if (w.empty()) continue;
    const std::string key = "line " + std::to_string(line_no);
    if (w.size() != values_per_point)
      throw InputError(name, key, std::to_string(w.size()) + " values, the fields need " + std::to_string(values_per_point));
    std::size_t k = 0;
    for (std::size_t i = 0; i < h.fields.size(); ++i)
      for (int c = 0; c < h.fields[i].count; ++c, ++k) {
        double v;
        if (!parse_number(w[k], v)) {
          if (w[k] == "nan" || w[k] == "NaN" || w[k] == "-nan") {
            v = NAN;
          } else {
            throw InputError(name, key, "'" + std::string(w[k]) + "' is not a number (field '" + h.fields[i].name + "')");
          }
        }
        if (c == 0) first[i] = v;
      }
    b.add(first.data());
    ++point;
  }
  return std::move(b.cloud);
}

// Binary points: AoS (record after record) or, decompressed, SoA (field after field).
PointCloud read_binary(const unsigned char* data, const PcdHeader& h, bool field_major) {
  CloudBuilder b(h.fields, h.points);
  std::vector<double> first(h.fields.size());
  std::vector<std::size_t> block(h.fields.size());  // SoA: where each field's values start
  std::size_t at = 0;
  for (std::size_t i = 0; i < h.fields.size(); ++i) {
    block[i] = at;
    at += h.points * static_cast<std::size_t>(h.fields[i].size) * h.fields[i].count;
  }
  for (std::size_t p = 0; p < h.points; ++p) {
    for (std::size_t i = 0; i < h.fields.size(); ++i) {
      const PcdField& f = h.fields[i];
      const std::size_t stride = static_cast<std::size_t>(f.size) * f.count;
      const unsigned char* v = field_major ? data + block[i] + p * stride : data + p * h.record_bytes + f.offset;
      first[i] = value_at(v, f);
    }
    b.add(first.data());
  }
  return std::move(b.cloud);
}

}  // namespace

PointCloud parse_pcd(std::string_view bytes, const std::string& name, const CloudReadOptions& options) {
  options.validate();
  const PcdHeader h = parse_pcd_header(bytes, name, options);
  const std::string_view data = bytes.substr(h.data_offset);
  const std::size_t need = h.points * h.record_bytes;  // < 20 M x 256 x 4096 x 8: no overflow
  PointCloud cloud;
  if (h.data == "ascii") {
    cloud = read_ascii(data, h, name);
  } else if (h.data == "binary") {
    if (data.size() < need)
      throw InputError(name, "binary data of " + size_text(data.size()) + " for " + std::to_string(h.points) +
                                 " points of " + std::to_string(h.record_bytes) + " bytes (" + size_text(need) + ")");
    cloud = read_binary(reinterpret_cast<const unsigned char*>(data.data()), h, false);
  } else {
    std::uint32_t sizes[2];  // compressed, uncompressed
    if (data.size() < sizeof sizes) throw InputError(name, "binary_compressed data cut short before its sizes");
    std::memcpy(sizes, data.data(), sizeof sizes);
    if (sizes[0] > data.size() - sizeof sizes)
      throw InputError(name, "binary_compressed: " + std::to_string(sizes[0]) + " compressed bytes declared, " +
                                 std::to_string(data.size() - sizeof sizes) + " in the file");
    // LZF's longest back-reference copies 264 bytes for 3: nothing it wrote expands
    // more than 88 times, so a larger claim is refused before any allocation.
    if (sizes[1] > kMaxDecompressedBytes)
      throw InputError(name, "binary_compressed: " + std::to_string(sizes[1]) + " bytes uncompressed, more than the " +
                                 size_text(kMaxDecompressedBytes) + " limit");
    if (static_cast<std::uint64_t>(sizes[1]) > 88ull * sizes[0] + 64)
      throw InputError(name, "binary_compressed: " + std::to_string(sizes[1]) + " bytes cannot come from " +
                                 std::to_string(sizes[0]) + " bytes of LZF");
    if (sizes[1] != need)
      throw InputError(name, "binary_compressed: " + std::to_string(sizes[1]) + " bytes uncompressed, the " +
                                 std::to_string(h.points) + " points need " + std::to_string(need));
    std::vector<unsigned char> raw(need + 1);  // lzf needs room to report overflow as an error
    const unsigned int got = need == 0 ? 0
                                       : lzf_decompress(data.data() + sizeof sizes, sizes[0], raw.data(),
                                                        static_cast<unsigned int>(raw.size()));
    if (got != need)
      throw InputError(name, "binary_compressed: the LZF data does not decompress to the " + std::to_string(need) +
                                 " bytes declared (corrupt or cut short)");
    cloud = read_binary(raw.data(), h, true);
  }
  cloud.cloud_from_sensor = h.viewpoint;
  return cloud;
}

PointCloud parse_float_records(std::string_view bytes, const std::string& name, CloudFormat format,
                               const CloudReadOptions& options) {
  options.validate();
  const std::size_t floats = format == CloudFormat::nuscenes_bin ? 5 : 4;
  const std::size_t record = floats * sizeof(float);
  const char* what = format == CloudFormat::nuscenes_bin ? "a nuScenes sweep (x y z intensity ring)"
                                                         : "a KITTI sweep (x y z reflectance)";
  if (bytes.size() % record != 0)
    throw InputError(name, std::to_string(bytes.size()) + " bytes is not a whole number of " + std::to_string(record) +
                               "-byte points of " + what);
  const std::size_t n = bytes.size() / record;
  if (n > options.max_points)
    throw InputError(name, std::to_string(n) + " points, more than the " + std::to_string(options.max_points) + " limit");
  PointCloud cloud;
  cloud.points.reserve(n);
  cloud.intensity.reserve(n);
  if (format == CloudFormat::nuscenes_bin) cloud.ring.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    float v[5];
    std::memcpy(v, bytes.data() + i * record, record);
    if (!std::isfinite(v[0]) || !std::isfinite(v[1]) || !std::isfinite(v[2])) {
      ++cloud.dropped_non_finite;
      continue;
    }
    cloud.points.emplace_back(v[0], v[1], v[2]);
    cloud.intensity.push_back(std::isfinite(v[3]) ? v[3] : 0.0f);
    if (format == CloudFormat::nuscenes_bin)
      cloud.ring.push_back(std::isfinite(v[4]) && std::abs(v[4]) < 1e6 ? static_cast<int>(v[4]) : -1);
  }
  if (format == CloudFormat::kitti_bin) recover_rings_from_scan_order(cloud, 64);  // the HDL-64E, stored laser by laser
  return cloud;
}

PointCloud parse_ply_points(std::string_view bytes, const std::string& name, const CloudReadOptions& options) {
  options.validate();
  const PlyMesh ply = read_ply_points(name, bytes);
  if (ply.positions.size() > options.max_points)
    throw InputError(name, "holds " + std::to_string(ply.positions.size()) + " points, past the point limit of " +
                               std::to_string(options.max_points));
  PointCloud cloud;
  cloud.points.reserve(ply.positions.size());
  for (std::size_t i = 0; i < ply.positions.size(); ++i) {
    const Eigen::Vector3f p = ply.positions[i].cast<float>();
    if (!p.allFinite()) {
      ++cloud.dropped_non_finite;
      continue;
    }
    cloud.points.push_back(p);
    if (!ply.intensity.empty()) cloud.intensity.push_back(ply.intensity[i]);
  }
  return cloud;
}

PointCloud read_point_cloud(const std::string& path, CloudFormat format, const CloudReadOptions& options) {
  options.validate();
  const std::string bytes = read_file(path, kMaxCloudFileBytes);
  switch (format) {
    case CloudFormat::pcd: return parse_pcd(bytes, path, options);
    case CloudFormat::ply: return parse_ply_points(bytes, path, options);
    default: return parse_float_records(bytes, path, format, options);
  }
}

PointCloud read_point_cloud(const std::string& path, const CloudReadOptions& options) {
  const std::optional<CloudFormat> format = cloud_format_of(path);
  if (!format) throw InputError(path, "not a point cloud this reads (.pcd, KITTI .bin, nuScenes .pcd.bin, .ply)");
  return read_point_cloud(path, *format, options);
}

}  // namespace mv

namespace mv {

std::string format_kitti_bin(const PointCloud& cloud) {
  cloud.check_fields("<cloud>");
  static_assert(sizeof(float) == 4 && std::endian::native == std::endian::little, "KITTI .bin is little-endian float32");
  std::string out(cloud.size() * 4 * sizeof(float), '\0');
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const float v[4] = {cloud.points[i].x(), cloud.points[i].y(), cloud.points[i].z(),
                        cloud.intensity.empty() ? 0.0f : cloud.intensity[i]};
    std::memcpy(out.data() + i * sizeof v, v, sizeof v);
  }
  return out;
}

void write_kitti_bin(const std::string& path, const PointCloud& cloud) {
  write_file_atomically(path, format_kitti_bin(cloud));
}

}  // namespace mv
