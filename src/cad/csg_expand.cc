// Walking a BRL-CAD object down to its regions and writing each region's solid as an
// expression DAG (cad/csg_expr.h). Iterative throughout: a hostile database cannot
// overflow the stack, however deep its trees.
#include <cstring>
#include <limits>
#include <map>
#include <utility>

#include "cad/csg_expr.h"
#include "geometry/error.h"

namespace mv::brlcad::detail {
namespace {

constexpr std::size_t kUnset = std::numeric_limits<std::size_t>::max();

// A boolean applied to everything below it from a `-` or `+` above region level.
struct Modifier {
  BoolOp op = BoolOp::subtract;
  const Tree* cutter = nullptr;
  Eigen::Matrix4d object_from_cutter = Eigen::Matrix4d::Identity();
};

class Expander {
 public:
  Expander(const Database& db, const CsgOptions& options, const std::string& path)
      : db_(db), options_(options), path_(path) {}

  std::vector<RegionProgram> regions_of(const std::string& object);

 private:
  std::size_t compile(const Tree* tree, const Eigen::Matrix4d& object_from_tree, RegionProgram& p);
  std::size_t leaf_node(const Solid* solid, const Eigen::Matrix4d& placement, RegionProgram& p);
  RegionProgram bare_solid(const std::string& name, const std::string& path, const Solid& solid,
                           const Eigen::Matrix4d& placement);
  void apply_modifiers(const std::vector<Modifier>& modifiers, RegionProgram& p);
  void check_depth(std::size_t depth, const std::string& where) const {
    if (depth > options_.max_depth)
      throw InputError(path_, where + ": its tree is more than " + std::to_string(options_.max_depth) + " levels deep");
  }

  const Database& db_;
  const CsgOptions& options_;
  const std::string& path_;
  std::size_t leaf_instances_ = 0;
};

std::size_t new_node(RegionProgram& p, Expr::Kind kind) {
  p.nodes.push_back(Expr{kind, 0, {}});
  return p.nodes.size() - 1;
}

void attach(RegionProgram& p, std::size_t parent, std::size_t slot, std::size_t child) {
  if (slot == kUnset)
    p.nodes[parent].children.push_back(child);
  else
    p.nodes[parent].children[slot] = child;
}

// The memo key of a combination placed by a matrix: its name and the matrix's bytes.
std::string memo_key(const std::string& name, const Eigen::Matrix4d& m) {
  std::string key = name;
  key.push_back('\0');
  key.append(reinterpret_cast<const char*>(m.data()), sizeof(double) * 16);
  return key;
}

std::size_t Expander::leaf_node(const Solid* solid, const Eigen::Matrix4d& placement, RegionProgram& p) {
  if (solid && ++leaf_instances_ > options_.max_leaf_instances)
    throw InputError(path_, p.name + ": the object expands to more than " +
                                std::to_string(options_.max_leaf_instances) + " solid instances");
  const std::size_t n = new_node(p, Expr::Kind::leaf);
  p.nodes[n].leaf = p.leaves.size();
  p.leaves.push_back({solid, placement, std::nullopt});
  return n;
}

std::size_t Expander::compile(const Tree* tree, const Eigen::Matrix4d& object_from_tree, RegionProgram& p) {
  struct Work {
    const Tree* node;
    Eigen::Matrix4d placement;
    std::size_t parent, slot;  // slot kUnset: append to the parent's children
    std::size_t depth;
  };
  const std::size_t root = new_node(p, Expr::Kind::union_all);
  std::map<std::string, std::size_t> memo;
  std::vector<Work> stack{{tree, object_from_tree, root, kUnset, 0}};
  while (!stack.empty()) {
    const Work w = stack.back();
    stack.pop_back();
    check_depth(w.depth, p.name);
    const Tree* t = w.node;
    const Expr::Kind parent_kind = p.nodes[w.parent].kind;
    if (!t->is_leaf()) {
      if (t->op == BoolOp::subtract) {
        // ((A - B1) - B2) - ...: one difference, the base first.
        const std::size_t n = new_node(p, Expr::Kind::difference);
        p.nodes[n].children.push_back(kUnset);
        attach(p, w.parent, w.slot, n);
        const Tree* base = t;
        while (!base->is_leaf() && base->op == BoolOp::subtract) {
          stack.push_back({base->right.get(), w.placement, n, kUnset, w.depth + 1});
          base = base->left.get();
        }
        stack.push_back({base, w.placement, n, 0, w.depth + 1});
        continue;
      }
      const Expr::Kind kind = t->op == BoolOp::union_op ? Expr::Kind::union_all : Expr::Kind::intersection;
      std::size_t into = w.parent;
      if (parent_kind != kind || w.slot != kUnset) {  // not flattened into the parent
        into = new_node(p, kind);
        attach(p, w.parent, w.slot, into);
      }
      stack.push_back({t->right.get(), w.placement, into, kUnset, w.depth + 1});
      stack.push_back({t->left.get(), w.placement, into, kUnset, w.depth + 1});
      continue;
    }
    const Eigen::Matrix4d placement = w.placement * t->matrix;
    if (const auto s = db_.solids.find(t->name); s != db_.solids.end()) {
      attach(p, w.parent, w.slot, leaf_node(&s->second, placement, p));
      continue;
    }
    const auto c = db_.combinations.find(t->name);
    if (c == db_.combinations.end())
      throw InputError(path_, p.name + ": refers to '" + t->name + "', which the database does not hold");
    const std::string key = memo_key(t->name, placement);
    if (const auto m = memo.find(key); m != memo.end()) {
      attach(p, w.parent, w.slot, m->second);
      continue;
    }
    // An empty combination is the empty set: a leaf with no solid.
    const std::size_t n = c->second.tree ? new_node(p, Expr::Kind::union_all) : leaf_node(nullptr, placement, p);
    memo.emplace(key, n);
    attach(p, w.parent, w.slot, n);
    if (c->second.tree) stack.push_back({c->second.tree.get(), placement, n, kUnset, w.depth + 1});
  }
  return root;
}

void Expander::apply_modifiers(const std::vector<Modifier>& modifiers, RegionProgram& p) {
  for (const Modifier& m : modifiers) {
    const std::size_t cutter = compile(m.cutter, m.object_from_cutter, p);
    const std::size_t n =
        new_node(p, m.op == BoolOp::subtract ? Expr::Kind::difference : Expr::Kind::intersection);
    p.nodes[n].children = {p.root, cutter};
    p.root = n;
  }
}

RegionProgram Expander::bare_solid(const std::string& name, const std::string& path, const Solid& solid,
                                   const Eigen::Matrix4d& placement) {
  RegionProgram p{name, path, nullptr, {}, {}, 0};
  p.root = leaf_node(&solid, placement, p);
  return p;
}

std::vector<RegionProgram> Expander::regions_of(const std::string& object) {
  std::vector<RegionProgram> out;
  struct Frame {
    std::string path;  // of the combination whose tree `node` is in
    const Tree* node;  // null: the named object itself
    Eigen::Matrix4d placement;
    std::vector<Modifier> modifiers;
    std::size_t depth;
  };
  std::vector<Frame> stack{{"", nullptr, Eigen::Matrix4d::Identity(), {}, 0}};
  while (!stack.empty()) {
    Frame f = std::move(stack.back());
    stack.pop_back();
    check_depth(f.depth, object);
    if (f.node && !f.node->is_leaf()) {
      Frame left{f.path, f.node->left.get(), f.placement, f.modifiers, f.depth + 1};
      if (f.node->op == BoolOp::union_op)
        stack.push_back({f.path, f.node->right.get(), f.placement, f.modifiers, f.depth + 1});
      else  // the cutter applies after what the left side already carries
        left.modifiers.push_back({f.node->op, f.node->right.get(), f.placement});
      stack.push_back(std::move(left));
      continue;
    }
    const std::string& name = f.node ? f.node->name : object;
    const std::string path = f.path.empty() ? name : f.path + "/" + name;
    const Eigen::Matrix4d placement = f.node ? Eigen::Matrix4d(f.placement * f.node->matrix) : f.placement;
    if (const auto s = db_.solids.find(name); s != db_.solids.end()) {
      RegionProgram p = bare_solid(name, path, s->second, placement);
      apply_modifiers(f.modifiers, p);
      out.push_back(std::move(p));
      continue;
    }
    const auto c = db_.combinations.find(name);
    if (c == db_.combinations.end())
      throw InputError(path_, "'" + name + "': the database holds no object of that name");
    if (!c->second.tree) continue;  // an empty group or region: nothing to draw
    // An air region is space (a crew compartment, an engine bay's air), not material:
    // no sensor sees it, and drawn it would coincide with the walls around it.
    if (c->second.region && c->second.aircode != 0) continue;
    if (c->second.region) {
      RegionProgram p{name, path, &c->second, {}, {}, 0};
      p.root = compile(c->second.tree.get(), placement, p);
      apply_modifiers(f.modifiers, p);
      out.push_back(std::move(p));
      continue;
    }
    stack.push_back({path, c->second.tree.get(), placement, std::move(f.modifiers), f.depth + 1});
  }
  return out;
}

}  // namespace

std::vector<RegionProgram> region_programs(const Database& db, const std::string& object, const CsgOptions& options,
                                           const std::string& path) {
  Expander e(db, options, path);
  return e.regions_of(object);
}

}  // namespace mv::brlcad::detail
