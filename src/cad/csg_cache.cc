// cad/csg_cache.cc: evaluated regions on disk (cad/csg_cache.h).
//
// Entry layout (native byte order; the cache belongs to one machine):
//   "MVCSG3\n", string key, u64 region count, then per region: string name, string
//   path, string failure, i64 tessellated, booleans, skipped, failed, closed; u64 nv,
//   nt; nv*3 f64; nt*3 i32; then the report: i64 x 10 counters, u64 count + strings of
//   `abandoned`. A string is a u64 length and its bytes.
#include "cad/csg_cache.h"

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <system_error>

#include "geometry/error.h"
#include "geometry/file_io.h"

namespace mv::brlcad {
namespace {

constexpr std::string_view kMagic = "MVCSG3\n";
// Part of every key. Raise it with any change to what evaluate_object returns for the
// same file and options (tessellation, booleans, the tube rewrite, fallbacks): entries
// of the old code then miss instead of standing in for the new code's results.
constexpr int kEvaluationVersion = 3;

// FNV-1a, 64 bits: a content fingerprint for the key (not security).
std::uint64_t fnv1a(std::string_view bytes, std::uint64_t h = 1469598103934665603ull) {
  for (const unsigned char c : bytes) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

class Writer {
 public:
  template <class T>
  void put(const T& v) {
    out_.append(reinterpret_cast<const char*>(&v), sizeof(T));
  }
  void put_string(const std::string& s) {
    put<std::uint64_t>(s.size());
    out_ += s;
  }
  void put_bytes(const void* p, std::size_t n) { out_.append(static_cast<const char*>(p), n); }
  std::string take() { return std::move(out_); }

 private:
  std::string out_;
};

// Reads what a Writer wrote; every read is bounds-checked and a failure sticks.
class Reader {
 public:
  explicit Reader(std::string_view in) : in_(in) {}
  template <class T>
  bool get(T& v) {
    return get_bytes(&v, sizeof(T));
  }
  bool get_bytes(void* p, std::size_t n) {
    if (!ok_ || in_.size() - pos_ < n) return ok_ = false;
    std::memcpy(p, in_.data() + pos_, n);
    pos_ += n;
    return true;
  }
  bool get_string(std::string& s) {
    std::uint64_t n = 0;
    if (!get(n) || n > in_.size() - pos_) return ok_ = false;
    s.assign(in_.data() + pos_, n);
    pos_ += n;
    return true;
  }
  // A count of items of `item_bytes` each that the rest of the input can hold.
  bool get_count(std::uint64_t& n, std::size_t item_bytes) {
    return get(n) && (n <= (in_.size() - pos_) / item_bytes || (ok_ = false));
  }
  bool at_end() const { return ok_ && pos_ == in_.size(); }

 private:
  std::string_view in_;
  std::size_t pos_ = 0;
  bool ok_ = true;
};

std::string entry_path(const std::string& dir, const std::string& key) {
  char name[32];
  std::snprintf(name, sizeof name, "%016llx.mvcsg", static_cast<unsigned long long>(fnv1a(key)));
  return (std::filesystem::path(dir) / name).string();
}

}  // namespace

std::string csg_cache_key(std::string_view file_bytes, const std::vector<std::string>& objects, const CsgOptions& o) {
  char text[512];
  const TessellationTolerance& t = o.tolerance;
  std::snprintf(text, sizeof text,
                "file %016llx %zu; tol %.17g %.17g %.17g %.17g %d %d; limits %zu %zu %zu; seconds %.17g; "
                "memory %zu; isolate %d; version %d; objects",
                static_cast<unsigned long long>(fnv1a(file_bytes)), file_bytes.size(), t.object_relative, t.absolute_mm, t.relative,
                t.normal_deg, t.min_segments, t.max_segments, o.max_leaf_instances, o.max_depth, o.max_triangles,
                o.region_seconds, o.worker_memory_mb, int(o.isolate), kEvaluationVersion);
  std::string key = text;
  for (const std::string& object : objects) {  // length-prefixed: a name may hold any bytes
    key.append(" ").append(std::to_string(object.size())).append(":").append(object);
  }
  return key;
}

std::string encode_cached_object(const std::string& key, const std::vector<RegionMesh>& regions,
                                 const CsgReport& report) {
  Writer w;
  w.put_bytes(kMagic.data(), kMagic.size());
  w.put_string(key);
  w.put<std::uint64_t>(regions.size());
  for (const RegionMesh& r : regions) {
    w.put_string(r.name);
    w.put_string(r.path);
    w.put_string(r.failure);
    for (const std::int64_t v : {std::int64_t(r.triangles_tessellated), std::int64_t(r.booleans),
                                 std::int64_t(r.booleans_skipped), std::int64_t(r.booleans_failed),
                                 std::int64_t(r.closed)})
      w.put(v);
    w.put<std::uint64_t>(r.mesh.positions.size());
    w.put<std::uint64_t>(r.mesh.triangles.size());
    for (const Eigen::Vector3d& p : r.mesh.positions) w.put_bytes(p.data(), 3 * sizeof(double));
    for (const auto& t : r.mesh.triangles) w.put_bytes(t.data(), 3 * sizeof(int));
  }
  for (const std::size_t v : {report.regions, report.empty_regions, report.solids_tessellated,
                              report.triangles_tessellated, report.booleans, report.booleans_skipped,
                              report.booleans_failed, report.triangles, report.open_regions,
                              report.duplicate_regions})
    w.put<std::int64_t>(static_cast<std::int64_t>(v));
  w.put<std::uint64_t>(report.abandoned.size());
  for (const std::string& a : report.abandoned) w.put_string(a);
  return w.take();
}

std::optional<CachedObject> decode_cached_object(std::string_view bytes, const std::string& key, const Database* db) {
  Reader r(bytes);
  std::string magic(kMagic.size(), '\0'), stored_key;
  if (!r.get_bytes(magic.data(), magic.size()) || magic != kMagic || !r.get_string(stored_key) || stored_key != key)
    return std::nullopt;
  CachedObject out;
  std::uint64_t count = 0;
  if (!r.get_count(count, 3 * 8 + 5 * 8 + 2 * 8)) return std::nullopt;
  out.regions.resize(count);
  for (RegionMesh& m : out.regions) {
    std::int64_t v[5];
    std::uint64_t nv = 0, nt = 0;
    if (!r.get_string(m.name) || !r.get_string(m.path) || !r.get_string(m.failure) || !r.get_bytes(v, sizeof v))
      return std::nullopt;
    // Only what encode writes: counts that fit their fields, closed 0 or 1.
    if (v[0] < 0 || v[4] < 0 || v[4] > 1) return std::nullopt;
    for (int k = 1; k <= 3; ++k)
      if (v[k] < 0 || v[k] > std::numeric_limits<int>::max()) return std::nullopt;
    m.triangles_tessellated = static_cast<std::size_t>(v[0]);
    m.booleans = static_cast<int>(v[1]);
    m.booleans_skipped = static_cast<int>(v[2]);
    m.booleans_failed = static_cast<int>(v[3]);
    m.closed = v[4] != 0;
    if (!r.get(nv) || !r.get(nt) || nv > bytes.size() / (3 * sizeof(double)) || nt > bytes.size() / (3 * sizeof(int)))
      return std::nullopt;
    m.mesh.positions.resize(nv);
    for (auto& p : m.mesh.positions)
      if (!r.get_bytes(p.data(), 3 * sizeof(double))) return std::nullopt;
    m.mesh.triangles.resize(nt);
    for (auto& t : m.mesh.triangles) {
      if (!r.get_bytes(t.data(), 3 * sizeof(int))) return std::nullopt;
      for (const int k : t)
        if (k < 0 || static_cast<std::uint64_t>(k) >= nv) return std::nullopt;
    }
    if (db) {
      const auto it = db->combinations.find(m.name);
      if (it != db->combinations.end() && it->second.region) m.region = &it->second;
    }
  }
  std::int64_t c[10];
  if (!r.get_bytes(c, sizeof c)) return std::nullopt;
  CsgReport& rep = out.report;
  std::size_t* fields[] = {&rep.regions,  &rep.empty_regions,   &rep.solids_tessellated,
                           &rep.triangles_tessellated, &rep.booleans, &rep.booleans_skipped,
                           &rep.booleans_failed, &rep.triangles, &rep.open_regions,
                           &rep.duplicate_regions};
  for (int i = 0; i < 10; ++i) {
    if (c[i] < 0) return std::nullopt;
    *fields[i] = static_cast<std::size_t>(c[i]);
  }
  std::uint64_t abandoned = 0;
  if (!r.get_count(abandoned, 8)) return std::nullopt;
  rep.abandoned.resize(abandoned);
  for (std::string& a : rep.abandoned)
    if (!r.get_string(a)) return std::nullopt;
  rep.abandoned_regions = rep.abandoned.size();
  if (!r.at_end()) return std::nullopt;
  return out;
}

std::optional<CachedObject> load_cached_object(const std::string& dir, const std::string& key, const Database& db) {
  const std::string path = entry_path(dir, key);
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) return std::nullopt;
  try {
    return decode_cached_object(read_file(path, std::uintmax_t{4} << 30), key, &db);
  } catch (const InputError&) {
    return std::nullopt;  // unreadable: evaluate again
  }
}

std::string store_cached_object(const std::string& dir, const std::string& key, const std::vector<RegionMesh>& regions,
                                const CsgReport& report) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return "cannot create " + dir + ": " + ec.message();
  try {
    write_file_atomically(entry_path(dir, key), encode_cached_object(key, regions, report));
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace mv::brlcad
