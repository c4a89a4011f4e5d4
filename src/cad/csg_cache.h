// cad/csg_cache.h
// Evaluated regions kept on disk, so a BRL-CAD database's booleans are run once: the
// M35 takes over a minute to evaluate and well under a second to load again. An entry
// is keyed by the database file's bytes, the object and every option that changes the
// result (tessellation, limits, the time limit), and the evaluation's version
// (kEvaluationVersion in csg_cache.cc: raise it when the evaluation changes); a different
// file, object or option simply misses. Entries are written whole to a temporary file
// and renamed, so a reader never sees half an entry; a damaged entry reads as a miss.
// Lengths in millimetres, in the object's frame (as cad/csg.h).
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "cad/brlcad_db.h"
#include "cad/csg.h"

namespace mv::brlcad {

// The key of `objects` (evaluated together, cad/csg.h evaluate_objects) of the database
// whose file holds `file_bytes`, under `options`.
std::string csg_cache_key(std::string_view file_bytes, const std::vector<std::string>& objects,
                          const CsgOptions& options);

// The cached regions and report for `key` in `dir`, or nullopt (no entry, another
// key, or an entry that does not decode). Region pointers are looked up in `db`.
struct CachedObject {
  std::vector<RegionMesh> regions;
  CsgReport report;
};
std::optional<CachedObject> load_cached_object(const std::string& dir, const std::string& key, const Database& db);

// Writes the entry (creating `dir`); returns an empty string, or why it could not (the
// import goes on without the cache).
std::string store_cached_object(const std::string& dir, const std::string& key, const std::vector<RegionMesh>& regions,
                                const CsgReport& report);

// The entry's bytes and their decoding, for the fuzz harness and tests. decode returns
// nullopt for anything malformed, never throws, and allocates at most what the bytes
// can fill.
std::string encode_cached_object(const std::string& key, const std::vector<RegionMesh>& regions,
                                 const CsgReport& report);
std::optional<CachedObject> decode_cached_object(std::string_view bytes, const std::string& key, const Database* db);

}  // namespace mv::brlcad
