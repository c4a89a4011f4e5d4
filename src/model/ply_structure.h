// model/ply_structure.h
// A whole check of a PLY file's structure (http://paulbourke.net/dataformats/ply/),
// header and body, before assimp reads it: assimp 5.2 loops on a header without
// end_header, asserts in its triangulation on malformed bodies and trusts counts.
#pragma once

#include <string>
#include <string_view>

namespace mv {

// Throws InputError(path, "line N" | "", problem) unless `data` is a PLY file whose
//   - header lines are all known (ply, format, comment, obj_info, element, property,
//     end_header) within the first 64 KB, with known types;
//   - body holds exactly the elements the header declares: for ASCII one element per
//     line, every value a number of its type; for binary exactly the bytes they need;
//   - elements are vertex and face only; the vertex element has x, y and z; the face
//     element has one list, vertex_indices (or vertex_index), of at least 3 entries,
//     each a vertex index the file has.
// Bytes after the last element are allowed.
void check_ply_structure(const std::string& path, std::string_view data);

}  // namespace mv
