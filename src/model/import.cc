#include "model/import.h"

#include <assimp/material.h>
#include <pwd.h>
#include <unistd.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <Eigen/Geometry>
#include <assimp/Importer.hpp>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <utility>
#include <vector>

#include "geometry/error.h"
#include "geometry/file_io.h"
#include "model/mesh_preflight.h"
#include "model/ply_structure.h"

namespace mv {
namespace {

Eigen::Vector3d axis_vector(Axis a) {
  switch (a) {
    case Axis::pos_x: return Eigen::Vector3d::UnitX();
    case Axis::neg_x: return -Eigen::Vector3d::UnitX();
    case Axis::pos_y: return Eigen::Vector3d::UnitY();
    case Axis::neg_y: return -Eigen::Vector3d::UnitY();
    case Axis::pos_z: return Eigen::Vector3d::UnitZ();
    case Axis::neg_z: return -Eigen::Vector3d::UnitZ();
  }
  return Eigen::Vector3d::UnitX();
}

Eigen::Matrix4d to_eigen(const aiMatrix4x4& m) {
  Eigen::Matrix4d e;
  e << m.a1, m.a2, m.a3, m.a4, m.b1, m.b2, m.b3, m.b4, m.c1, m.c2, m.c3, m.c4, m.d1, m.d2, m.d3, m.d4;
  return e;
}

bool is_named(const aiMaterial* m) {
  if (!m) return false;
  const aiString name = m->GetName();
  return name.length > 0 && std::string(name.C_Str()) != AI_DEFAULT_MATERIAL_NAME;
}

Material material_from(const aiMaterial* m) {
  Material out;
  aiColor4D c;
  if (m->Get(AI_MATKEY_COLOR_DIFFUSE, c) == aiReturn_SUCCESS || m->Get(AI_MATKEY_BASE_COLOR, c) == aiReturn_SUCCESS)
    out.albedo = Eigen::Vector3d(c.r, c.g, c.b).cwiseMax(0.0).cwiseMin(1.0);
  return out;
}

// ImportOptions::fit_size_m: each axis scaled about the bounding box centre of the
// vertices the triangles use.
void fit_to_size(const std::string& path, std::vector<Eigen::Vector3d>& positions,
                 const std::vector<std::array<int, 3>>& triangles, const Eigen::Vector3d& size) {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (const auto& t : triangles)
    for (const int i : t) {
      lo = lo.cwiseMin(positions[static_cast<std::size_t>(i)]);
      hi = hi.cwiseMax(positions[static_cast<std::size_t>(i)]);
    }
  const Eigen::Vector3d extent = hi - lo, centre = 0.5 * (lo + hi);
  for (int a = 0; a < 3; ++a)
    if (!(extent[a] > 1e-9))
      throw InputError(path, "fit_size_m", std::string("the mesh is flat along the model's ") + "xyz"[a] + ": it cannot be fitted to a box");
  const Eigen::Vector3d scale = size.cwiseQuotient(extent);
  for (Eigen::Vector3d& p : positions) p = centre + (p - centre).cwiseProduct(scale);
}

// The BREP of a triangle soup in the model frame, named after the file; fitted and
// recentred when asked.
Model model_from_soup(const std::string& path, std::vector<Eigen::Vector3d> positions,
                      const std::vector<std::array<int, 3>>& triangles, const std::vector<int>& triangle_surface,
                      std::vector<Surface> surfaces, const ImportOptions& options, ImportReport* report) {
  if (options.fit_size_m) {
    if (!(options.fit_size_m->minCoeff() > 0 && options.fit_size_m->maxCoeff() <= kMaxFitSizeM))
      throw InputError(path, "fit_size_m", "each of length, height, width must be in (0, 1000] metres");
    if (!triangles.empty()) fit_to_size(path, positions, triangles, *options.fit_size_m);
  }
  Model model;
  try {
    model = build_brep(std::filesystem::path(path).stem().string(), positions, triangles, triangle_surface,
                       std::move(surfaces), options, report);
  } catch (const InputError& e) {
    throw InputError(path, e.key(), e.problem());  // name the file the user gave
  }
  if (options.recentre) recentre(model);
  return model;
}

// A PLY file read by model/ply_structure.h: one surface, polygons split into fans.
Model model_from_ply(const std::string& path, const PlyMesh& ply, const Eigen::Matrix3d& model_from_source,
                     const MeshLimits& limits, const ImportOptions& options, ImportReport* report) {
  std::vector<Eigen::Vector3d> positions;
  positions.reserve(ply.positions.size());
  for (const Eigen::Vector3d& p : ply.positions) positions.push_back(model_from_source * p);
  std::vector<std::array<int, 3>> triangles;
  std::size_t begin = 0;
  for (const std::size_t end : ply.face_ends) {
    for (std::size_t k = begin + 1; k + 1 < end; ++k)
      triangles.push_back({static_cast<int>(ply.indices[begin]), static_cast<int>(ply.indices[k]), static_cast<int>(ply.indices[k + 1])});
    if (triangles.size() > limits.max_triangles)
      throw InputError(path, "the model holds more than " + std::to_string(limits.max_triangles) + " triangles");
    begin = end;
  }
  const std::vector<int> triangle_surface(triangles.size(), 0);
  return model_from_soup(path, std::move(positions), triangles, triangle_surface, {{"mesh_0", Material{}}}, options, report);
}

}  // namespace

const char* to_string(Axis a) {
  switch (a) {
    case Axis::pos_x: return "+x";
    case Axis::neg_x: return "-x";
    case Axis::pos_y: return "+y";
    case Axis::neg_y: return "-y";
    case Axis::pos_z: return "+z";
    case Axis::neg_z: return "-z";
  }
  return "?";
}

std::string default_cache_dir() {
  // The passwd entry, not $HOME: configuration does not come from the environment.
  // getpwuid_r: ImportOptions are made on several threads at once.
  passwd entry{};
  passwd* user = nullptr;
  std::vector<char> buffer(16384);
  if (::getpwuid_r(::getuid(), &entry, buffer.data(), buffer.size(), &user) != 0 || !user || !user->pw_dir ||
      !*user->pw_dir)
    return "";
  return (std::filesystem::path(user->pw_dir) / ".cache" / "modelview" / "brlcad").string();
}

std::optional<Axis> axis_from_string(std::string_view s) {
  bool negative = false;
  if (!s.empty() && (s.front() == '+' || s.front() == '-')) {
    negative = s.front() == '-';
    s.remove_prefix(1);
  }
  if (s.size() != 1) return std::nullopt;
  switch (std::tolower(static_cast<unsigned char>(s.front()))) {
    case 'x': return negative ? Axis::neg_x : Axis::pos_x;
    case 'y': return negative ? Axis::neg_y : Axis::pos_y;
    case 'z': return negative ? Axis::neg_z : Axis::pos_z;
    default: return std::nullopt;
  }
}

bool is_brlcad_database(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext == ".asc";
}

ImportOptions import_defaults_for(const std::string& path) {
  ImportOptions o;
  if (is_brlcad_database(path)) {
    o.up = Axis::pos_z;
    o.forward = Axis::pos_x;
    o.metres_per_unit = 0.001;
  }
  return o;
}

Eigen::Matrix3d model_from_source(const std::string& path, const ImportOptions& options) {
  if (!std::isfinite(options.metres_per_unit) || options.metres_per_unit <= 0)
    throw InputError(path, "metres_per_unit", "must be a finite number > 0, got " + std::to_string(options.metres_per_unit));
  const Eigen::Vector3d forward = axis_vector(options.forward);
  const Eigen::Vector3d up = axis_vector(options.up);
  if (std::abs(forward.dot(up)) > 0.5)
    throw InputError(path, "up/forward",
                     std::string("up (") + to_string(options.up) + ") and forward (" + to_string(options.forward) +
                         ") must be different axes");
  // Rows are the source directions of the model's +x, +y, +z: p_model = R p_source.
  // The third row is forward x up, so R is a proper rotation (det +1).
  Eigen::Matrix3d m;
  m.row(0) = forward.transpose();
  m.row(1) = up.transpose();
  m.row(2) = forward.cross(up).transpose();
  return m * options.metres_per_unit;
}

Model import_model(const std::string& path, const ImportOptions& options, ImportReport* report) {
  if (!options.object.empty())
    throw InputError(path, "object", "names an object of a BRL-CAD database (.asc); this file is a mesh");
  const MeshLimits limits;
  const MeshPreflight preflight = preflight_mesh_file(path, limits);
  const Eigen::Matrix3d model_from_source = mv::model_from_source(path, options);

  if (preflight.ply) return model_from_ply(path, *preflight.ply, model_from_source, limits, options, report);

  Assimp::Importer importer;
  // Points and lines are not surfaces; drop them rather than fail on mixed files.
  importer.SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE, aiPrimitiveType_POINT | aiPrimitiveType_LINE);
  // We weld and drop degenerates ourselves (counted in the report), so assimp
  // only triangulates, sorts primitives and validates.
  const aiScene* scene =
      importer.ReadFile(path, aiProcess_Triangulate | aiProcess_SortByPType | aiProcess_ValidateDataStructure);
  if (!scene) {
    const std::string why = importer.GetErrorString();
    throw InputError(path, why.empty() ? "cannot be read as a mesh" : why);
  }
  if (!scene->mRootNode || scene->mNumMeshes == 0)
    throw InputError(path, "contains no triangle meshes");

  std::vector<Eigen::Vector3d> positions;
  std::vector<std::array<int, 3>> triangles;
  std::vector<int> triangle_surface;
  std::vector<Surface> surfaces;
  std::map<std::string, int> surface_by_name;
  auto surface_for = [&](unsigned mesh_index) {
    const aiMesh* mesh = scene->mMeshes[mesh_index];
    const aiMaterial* mat = mesh->mMaterialIndex < scene->mNumMaterials ? scene->mMaterials[mesh->mMaterialIndex] : nullptr;
    std::string name;
    if (is_named(mat))
      name = mat->GetName().C_Str();
    else if (mesh->mName.length > 0)
      name = mesh->mName.C_Str();
    else
      name = "mesh_" + std::to_string(mesh_index);
    const auto it = surface_by_name.find(name);
    if (it != surface_by_name.end()) return it->second;
    surfaces.push_back({name, is_named(mat) ? material_from(mat) : Material{}});
    return surface_by_name[name] = static_cast<int>(surfaces.size()) - 1;
  };

  // Walk the node tree with an explicit stack: a hostile file cannot overflow ours.
  // The preflight bounds glTF graphs; these bounds hold for every format.
  std::vector<std::pair<const aiNode*, Eigen::Matrix4d>> stack{{scene->mRootNode, Eigen::Matrix4d::Identity()}};
  std::uint64_t nodes_seen = 0;
  while (!stack.empty()) {
    if (++nodes_seen > limits.max_node_instances)
      throw InputError(path, "the node tree holds more than " + std::to_string(limits.max_node_instances) + " nodes");
    const auto [node, parent_from_node] = stack.back();
    stack.pop_back();
    const Eigen::Matrix4d root_from_node = parent_from_node * to_eigen(node->mTransformation);
    const Eigen::Matrix3d linear = model_from_source * root_from_node.topLeftCorner<3, 3>();
    const Eigen::Vector3d shift = model_from_source * root_from_node.topRightCorner<3, 1>();
    // A mirroring node transform turns counter-clockwise into clockwise.
    const bool mirrored = linear.determinant() < 0;
    for (unsigned i = 0; i < node->mNumMeshes; ++i) {
      const unsigned mi = node->mMeshes[i];
      if (mi >= scene->mNumMeshes) throw InputError(path, "node " + std::string(node->mName.C_Str()), "mesh index out of range");
      const aiMesh* mesh = scene->mMeshes[mi];
      if (!(mesh->mPrimitiveTypes & aiPrimitiveType_TRIANGLE)) continue;
      if (triangles.size() + mesh->mNumFaces > limits.max_triangles)
        throw InputError(path, "the model holds more than " + std::to_string(limits.max_triangles) + " triangles");
      const int surface = surface_for(mi);
      const int base = static_cast<int>(positions.size());
      for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
        const aiVector3D& p = mesh->mVertices[v];
        positions.push_back(linear * Eigen::Vector3d(p.x, p.y, p.z) + shift);
      }
      for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
        const aiFace& face = mesh->mFaces[f];
        if (face.mNumIndices != 3) continue;
        std::array<int, 3> t{};
        for (int k = 0; k < 3; ++k) {
          if (face.mIndices[k] >= mesh->mNumVertices)
            throw InputError(path, std::string("mesh ") + mesh->mName.C_Str(), "face vertex index out of range");
          t[k] = base + static_cast<int>(face.mIndices[k]);
        }
        if (mirrored) std::swap(t[1], t[2]);
        triangles.push_back(t);
        triangle_surface.push_back(surface);
      }
    }
    for (unsigned c = 0; c < node->mNumChildren; ++c) stack.emplace_back(node->mChildren[c], root_from_node);
  }
  if (triangles.empty()) throw InputError(path, "contains no triangles");
  if (preflight.declared_triangles && triangles.size() < *preflight.declared_triangles)
    throw InputError(path, std::to_string(*preflight.declared_triangles - triangles.size()) + " of " +
                               std::to_string(*preflight.declared_triangles) +
                               " triangles have vertex indices out of range (or an index buffer shorter than declared)");

  return model_from_soup(path, std::move(positions), triangles, triangle_surface, std::move(surfaces), options, report);
}

}  // namespace mv
