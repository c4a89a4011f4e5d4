// model/ply_structure.h
// PLY files (http://paulbourke.net/dataformats/ply/), read and checked whole, header
// and body. Not through assimp: its 5.2 PLY reader loops on a header without
// end_header, asserts in its triangulation on malformed bodies, trusts counts, and
// crashed (SEGV) on headers it parsed differently from this check.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

namespace mv {

// A PLY file's vertices and faces, as ModelView keeps them.
struct PlyMesh {
  std::vector<Eigen::Vector3d> positions;   // the file's x, y, z (its own units and axes)
  std::vector<std::uint32_t> indices;       // every face's vertex indices, face after face
  std::vector<std::size_t> face_ends;       // face i is indices[face_ends[i-1] .. face_ends[i])
  // Per vertex, when the vertex element has a scalar `intensity` (or `reflectance`,
  // `scalar_intensity`): what point clouds carry; empty otherwise.
  std::vector<float> intensity;
};

inline constexpr std::uint64_t kMaxPlyVertices = 10'000'000;
inline constexpr std::uint64_t kMaxPlyFaces = 10'000'000;

// Reads a PLY file ModelView's own way (assimp 5.2's PLY reader crashed twice under
// fuzzing on files whose structure it read differently). Throws InputError(path,
// "line N" | "", problem) unless `data` is a PLY file whose
//   - header lines are all known (ply, format, comment, obj_info, element, property,
//     end_header, the last exactly so) within the first 64 KB, with known types;
//   - body holds exactly the elements the header declares: for ASCII one element per
//     line, every value a number of its type; for binary exactly the bytes they need;
//   - elements are vertex and face only (at most kMaxPlyVertices / kMaxPlyFaces); the
//     vertex element has x, y and z; the face element has one list, vertex_indices (or
//     vertex_index), of at least 3 entries, each a vertex index the file has; there is
//     at least one face.
// Bytes after the last element are allowed.
PlyMesh read_ply(const std::string& path, std::string_view data);

// The same checks for a PLY point cloud: the face element is optional (and its faces,
// when present, are read and checked but not needed); at least one vertex.
PlyMesh read_ply_points(const std::string& path, std::string_view data);

}  // namespace mv
