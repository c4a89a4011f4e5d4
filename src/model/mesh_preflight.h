// model/mesh_preflight.h
// Limits before work for mesh files: cheap checks of a file's own structure before
// assimp sees it, so a hostile file fails fast with a clear message instead of
// overflowing assimp's recursion, looping in its parser or instantiating gigabytes.
//   - the format must be one ModelView reads (.obj .ply .stl .off .gltf .glb);
//   - glTF (and GLB's JSON chunk): JSON nesting at most kMaxJsonDepth; the node graph
//     acyclic, at most kMaxNodeDepth deep, expanding to at most kMaxNodeInstances
//     node instances and kMaxTriangles triangles; node, mesh and accessor indices in range;
//   - PLY: read whole by ModelView itself (model/ply_structure.h), not by assimp;
//   - OFF: counts the file can hold, every face's vertex indices in range;
//   - STL (binary): the triangle count the file can hold.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "model/ply_structure.h"

namespace mv {

struct MeshLimits {
  std::uintmax_t max_file_bytes = std::uintmax_t{256} << 20;
  int max_json_depth = 64;           // nested JSON arrays/objects in a glTF
  int max_node_depth = 64;           // node tree depth (assimp recurses per level)
  std::uint64_t max_node_instances = 100'000;  // nodes after expanding shared children
  std::uint64_t max_triangles = 10'000'000;    // triangles after instancing
};

// What the preflight learnt that the import can check assimp's result against.
struct MeshPreflight {
  // glTF/GLB whose primitives are all plain triangle lists: the triangles the file
  // declares after instancing. assimp drops triangles whose vertex indices are out of
  // range without a word, so fewer triangles after the import means bad indices.
  std::optional<std::uint64_t> declared_triangles;
  // PLY: the file read whole (model/ply_structure.h); the import takes it from here.
  std::optional<PlyMesh> ply;
};

// Throws InputError(path, [key,] problem) when the file breaks one of the limits or
// its structure is malformed in a way the checks see. Reads the file (up to
// max_file_bytes). Returns normally when the file may be handed to assimp.
MeshPreflight preflight_mesh_file(const std::string& path, const MeshLimits& limits = {});

// The lower-case extension with its dot (".gltf"); "" when none.
std::string mesh_extension(const std::string& path);

}  // namespace mv
