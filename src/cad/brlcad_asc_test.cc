// Tests of the BRL-CAD .asc reader (cad/brlcad_db.h): small databases written here,
// with every value worked out by hand, and the sample vehicles of
// ../shared/data/brlcad-vehicles, whose counts were taken with grep and awk.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "cad/brlcad_db.h"
#include "geometry/error.h"

namespace mv::brlcad {
namespace {

constexpr const char* kIdentity = "1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1";

Database parse(const std::string& text) { return parse_asc(text, "test.asc"); }

// "line N: what" of the InputError parse_asc throws, or "no error".
std::string error_of(const std::string& text) {
  try {
    parse(text);
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "test.asc");
    return e.key() + ": " + e.problem();
  }
  return "no error";
}

// Levels of the tree (a lone leaf: 1), counted without recursion.
std::size_t depth(const Tree* tree) {
  std::size_t deepest = 0;
  std::vector<std::pair<const Tree*, std::size_t>> stack;
  if (tree) stack.push_back({tree, 1});
  while (!stack.empty()) {
    const auto [t, d] = stack.back();
    stack.pop_back();
    deepest = std::max(deepest, d);
    if (!t->is_leaf()) {
      stack.push_back({t->left.get(), d + 1});
      stack.push_back({t->right.get(), d + 1});
    }
  }
  return deepest;
}

void expect_leaf(const Tree* t, const std::string& name) {
  ASSERT_NE(t, nullptr);
  EXPECT_TRUE(t->is_leaf());
  EXPECT_EQ(t->name, name);
}

void expect_vec(const Eigen::Vector3d& v, double x, double y, double z, double tol = 1e-12) {
  EXPECT_NEAR(v.x(), x, tol);
  EXPECT_NEAR(v.y(), y, tol);
  EXPECT_NEAR(v.z(), z, tol);
}

using Rgb = std::array<unsigned char, 3>;

// ------------------------------------------------------------------ v4

// Every v4 record the reader keeps. The combination `part` reads, with GIFT precedence,
// ((box - ring) + can) u (egg - ground).
const std::string kV4 = std::string() +
                        "I 1 v4\n"
                        "  Test database  \n"
                        "S 20 box 8 1 2 3 10 0 0 10 20 0 0 20 0 0 0 30 10 0 30 10 20 30 0 20 30\n"
                        "S 16 ring 16 0 0 5 0 0 2 8 0 0 0 8 0 6 0 0 0 6 0 10 0 0 0 10 0\n"
                        "S 18 can 18 0 0 0 0 0 10 3 0 0 0 3 0 1 0 0 0 1 0 0 0 0 0 0 0\n"
                        "S 19 egg 19 5 5 5 2 0 0 0 3 0 0 0 4 0 0 0 0 0 0 0 0 0 0 0 0\n"
                        "S 24 ground 24 0 0 2 4 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0\n"
                        "C Y part 1001 0 5 0 5 100 1 10 20 30 1 1 0\n"
                        "plastic\n"
                        "sh=4 di=0.5\n"
                        "M u box " +
                        kIdentity +
                        " 0\n"
                        "M - ring 1 0 0 1 0 1 0 2 0 0 1 3 0 0 0 1 0\n"
                        "M + can 1 0 0 4 0 1 0 0 0 0 1 0 0 0 0 0.5 0\n"
                        "\n"
                        "M u egg " +
                        kIdentity +
                        " 0\n"
                        "M - ground " +
                        kIdentity +
                        "\n"
                        "C N group 0 0 1 0 0 0 0 0 0 0\n"  // 13 fields: no shader flags
                        "M u part " +
                        kIdentity +
                        " 0\n"
                        "C Y other 1500 0 1 0 0 0 0 0 0 0 0 0 0\n"
                        "M u egg " +
                        kIdentity +
                        " 0\n"
                        "C Y lonely 3000 0 0 0 0 0 0 0 0 0 0 0 0\n"
                        "m 0 1000 1999 200 100 50\n"
                        "w tube\n"
                        "0 4 6 0 0 0\n"
                        "1 4 6 0 0 10\n"
                        "END_PIPE tube\n"
                        "n slab 2\n"
                        "n 0 0 2 2\n"
                        "n 0 0 -1 0\n";

TEST(BrlcadAsc, V4Solids) {
  const Database db = parse(kV4);
  EXPECT_EQ(db.format_version, 4);
  EXPECT_EQ(db.title, "Test database");
  ASSERT_EQ(db.solids.size(), 7u);

  // GENARB8: vertex 1 absolute, the others relative to it.
  const Solid& box = db.solids.at("box");
  EXPECT_EQ(box.line, 3);
  EXPECT_STREQ(kind_name(box.shape), "arb8");
  const Arb8& a = std::get<Arb8>(box.shape);
  expect_vec(a.vertices[0], 1, 2, 3);
  expect_vec(a.vertices[1], 11, 2, 3);
  expect_vec(a.vertices[2], 11, 22, 3);
  expect_vec(a.vertices[6], 11, 22, 33);
  expect_vec(a.vertices[7], 1, 22, 33);

  // TOR: H is the normal scaled by the tube radius, A's length the major radius.
  const Tor& t = std::get<Tor>(db.solids.at("ring").shape);
  expect_vec(t.v, 0, 0, 5);
  expect_vec(t.h, 0, 0, 1);
  EXPECT_DOUBLE_EQ(t.r_h, 2.0);
  EXPECT_DOUBLE_EQ(t.r_a, 8.0);

  const Tgc& c = std::get<Tgc>(db.solids.at("can").shape);
  expect_vec(c.h, 0, 0, 10);
  expect_vec(c.a, 3, 0, 0);
  expect_vec(c.d, 0, 1, 0);

  const Ell& e = std::get<Ell>(db.solids.at("egg").shape);
  expect_vec(e.v, 5, 5, 5);
  expect_vec(e.b, 0, 3, 0);
  expect_vec(e.c, 0, 0, 4);

  // N = (0, 0, 2), d = 4: the same half-space as the unit normal with d = 2.
  const HalfSpace& h = std::get<HalfSpace>(db.solids.at("ground").shape);
  expect_vec(h.normal, 0, 0, 1);
  EXPECT_DOUBLE_EQ(h.distance, 2.0);

  // Pipe points are "id od bend x y z".
  const Pipe& p = std::get<Pipe>(db.solids.at("tube").shape);
  ASSERT_EQ(p.points.size(), 2u);
  EXPECT_DOUBLE_EQ(p.points[1].inner_diameter, 1.0);
  EXPECT_DOUBLE_EQ(p.points[1].outer_diameter, 4.0);
  EXPECT_DOUBLE_EQ(p.points[1].bend_radius, 6.0);
  expect_vec(p.points[1].position, 0, 0, 10);

  const Arbn& n = std::get<Arbn>(db.solids.at("slab").shape);
  ASSERT_EQ(n.planes.size(), 2u);
  EXPECT_TRUE(n.planes[0].isApprox(Eigen::Vector4d(0, 0, 1, 1)));
  EXPECT_TRUE(n.planes[1].isApprox(Eigen::Vector4d(0, 0, -1, 0)));
  EXPECT_EQ(db.solids.at("slab").line, 27);
}

TEST(BrlcadAsc, V4Combinations) {
  const Database db = parse(kV4);
  ASSERT_EQ(db.combinations.size(), 4u);
  const Combination& part = db.combinations.at("part");
  EXPECT_TRUE(part.region);
  EXPECT_EQ(part.line, 8);
  EXPECT_EQ(part.region_id, 1001);
  EXPECT_EQ(part.material_id, 5);
  EXPECT_EQ(part.los, 100);
  ASSERT_TRUE(part.rgb);
  EXPECT_EQ(*part.rgb, (Rgb{10, 20, 30}));
  EXPECT_EQ(part.shader, "plastic");

  // ((box - ring) + can) u (egg - ground)
  const Tree* root = part.tree.get();
  ASSERT_NE(root, nullptr);
  ASSERT_FALSE(root->is_leaf());
  EXPECT_EQ(root->op, BoolOp::union_op);
  const Tree* g1 = root->left.get();
  ASSERT_FALSE(g1->is_leaf());
  EXPECT_EQ(g1->op, BoolOp::intersect);
  expect_leaf(g1->right.get(), "can");
  ASSERT_FALSE(g1->left->is_leaf());
  EXPECT_EQ(g1->left->op, BoolOp::subtract);
  expect_leaf(g1->left->left.get(), "box");
  expect_leaf(g1->left->right.get(), "ring");
  const Tree* g2 = root->right.get();
  ASSERT_FALSE(g2->is_leaf());
  EXPECT_EQ(g2->op, BoolOp::subtract);
  expect_leaf(g2->left.get(), "egg");
  expect_leaf(g2->right.get(), "ground");

  // Translation in elements 3, 7, 11; element 15 (0.5) divided out: scale 2.
  const Eigen::Matrix4d& ring = g1->left->right->matrix;
  EXPECT_TRUE((ring.block<3, 3>(0, 0).isIdentity()));
  expect_vec(ring.block<3, 1>(0, 3), 1, 2, 3);
  Eigen::Matrix4d can = Eigen::Matrix4d::Identity() * 2.0;
  can(3, 3) = 1.0;
  can(0, 3) = 8.0;
  EXPECT_TRUE(g1->right->matrix.isApprox(can)) << g1->right->matrix;
  EXPECT_TRUE(g2->left->matrix.isIdentity());

  const Combination& group = db.combinations.at("group");
  EXPECT_FALSE(group.region);
  EXPECT_FALSE(group.rgb);
  EXPECT_EQ(group.shader, "");
  expect_leaf(group.tree.get(), "part");
  EXPECT_EQ(db.combinations.at("lonely").tree, nullptr);  // no members: empty

  // Own colour first, else the table's for the region id, else none.
  ASSERT_EQ(db.colour_table.size(), 1u);
  EXPECT_EQ(db.colour_table[0].low, 1000);
  EXPECT_EQ(db.colour_table[0].high, 1999);
  EXPECT_EQ(db.colour_of(part), (Rgb{10, 20, 30}));
  EXPECT_EQ(db.colour_of(db.combinations.at("other")), (Rgb{200, 100, 50}));
  EXPECT_EQ(db.colour_of(db.combinations.at("lonely")), std::nullopt);
  EXPECT_EQ(db.colour_of(group), std::nullopt);  // not a region: the table does not apply

  EXPECT_EQ(db.tops(), (std::vector<std::string>{"group", "lonely", "other", "slab", "tube"}));
}

TEST(BrlcadAsc, V4ShaderLinesAndRegionFlags) {
  // A shader line the flags do not announce still belongs to its combination; a
  // FASTGEN plate region (P) is a region.
  const Database db = parse(std::string("S 19 e 19 0 0 0 1 0 0 0 1 0 0 0 1 0 0 0 0 0 0 0 0 0 0 0 0\n") +
                            "C P plate 7 0 1 0 0 0 0 0 0 0 0 0 0\nglass\nM u e " + kIdentity + " 0\n");
  EXPECT_EQ(db.format_version, 4);
  EXPECT_EQ(db.title, "");
  EXPECT_TRUE(db.combinations.at("plate").region);
  EXPECT_EQ(db.combinations.at("plate").shader, "glass");
  expect_leaf(db.combinations.at("plate").tree.get(), "e");
}

TEST(BrlcadAsc, V4LongMemberLists) {
  // 100,000 union members: the groups are unioned as a balanced tree, 18 levels deep
  // (17 unions above the leaves), every member kept in order.
  std::string text = "S 19 e 19 0 0 0 1 0 0 0 1 0 0 0 1 0 0 0 0 0 0 0 0 0 0 0 0\nC N big 0 0 0 0 0 0 0 0 0 0\n";
  const std::string member = std::string("M u e ") + kIdentity + " 0\n";
  for (int i = 0; i < 100000; ++i) text += member;
  const Database db = parse(text);
  const Tree* tree = db.combinations.at("big").tree.get();
  EXPECT_EQ(depth(tree), 18u);
  std::size_t leaves = 0;
  std::vector<const Tree*> stack{tree};
  while (!stack.empty()) {
    const Tree* t = stack.back();
    stack.pop_back();
    if (t->is_leaf()) ++leaves;
    else stack.insert(stack.end(), {t->left.get(), t->right.get()});
  }
  EXPECT_EQ(leaves, 100000u);

  // A run of subtractions is a chain: 10,000 members deep is the limit.
  std::string chain =
      "S 19 e 19 0 0 0 1 0 0 0 1 0 0 0 1 0 0 0 0 0 0 0 0 0 0 0 0\nC N cut 0 0 0 0 0 0 0 0 0 0\n" + member;
  const std::string minus = std::string("M - e ") + kIdentity + " 0\n";
  for (int i = 1; i < 10000; ++i) chain += minus;
  EXPECT_EQ(depth(parse(chain).combinations.at("cut").tree.get()), 10000u);
  EXPECT_EQ(error_of(chain + minus),
            "line 10003: combination 'cut' has more than 10000 members joined by - or + in a row (its tree would be "
            "deeper than the limit)");
}

TEST(BrlcadAsc, V4Errors) {
  const std::string ell = "S 19 e 19 0 0 0 1 0 0 0 1 0 0 0 1 0 0 0 0 0 0 0 0 0 0 0 0\n";
  const std::string m = std::string(" ") + kIdentity + " 0\n";
  EXPECT_EQ(error_of("I 1 v4\ntitle\nS 20 a 8 1 2 3\n"), "line 3: solid (S) record has 7 fields, expected 28");
  EXPECT_EQ(error_of("S 19 e 19 0 0 nan 1 0 0 0 1 0 0 0 1 0 0 0 0 0 0 0 0 0 0 0 0\n"),
            "line 1: solid value: 'nan' is not a finite number");
  EXPECT_EQ(error_of("S 19 e 19 0 0 1e999 1 0 0 0 1 0 0 0 1 0 0 0 0 0 0 0 0 0 0 0 0\n"),
            "line 1: solid value: '1e999' is not a finite number");
  EXPECT_EQ(error_of("S 19 e 19 0 0 1e-999 1 0 0 0 1 0 0 0 1 0 0 0 0 0 0 0 0 0 0 0 0\n"), "no error");  // underflow: 0
  EXPECT_EQ(error_of("S 20 a 8 1e308 0 0 1e308 0 0 0 1 0 0 0 1 0 0 0 0 0 0 0 0 0 0 0 0\n"),
            "line 1: solid 'a' has values too large to be finite once converted");  // vertex 2 = 2e308
  EXPECT_EQ(error_of("S 19 e 19 0 0 x 1 0 0 0 1 0 0 0 1 0 0 0 0 0 0 0 0 0 0 0 0\n"),
            "line 1: solid value: 'x' is not a number");
  EXPECT_EQ(error_of("S 26 rpc 0 0 0 0 1 0 0 0 1 0 0 0 1 0 0 0 0 0 0 0 0 0 0 0 0\n"),
            "line 1: unsupported solid type 26 ('rpc')");
  EXPECT_EQ(error_of(ell + ell), "line 2: the name 'e' is defined twice");
  EXPECT_EQ(error_of(ell + "C N e 0 0 0 0 0 0 0 0 0 0\n"), "line 2: the name 'e' is defined twice");
  EXPECT_EQ(error_of(ell + "C N g 0 0 0 0 0 0 0 0 0 0\nM u e" + m + "M - f" + m),
            "line 4: 'g' refers to 'f', which is not defined");
  EXPECT_EQ(error_of("C N a 0 0 0 0 0 0 0 0 0 0\nM u b" + m + "C N b 0 0 0 0 0 0 0 0 0 0\nM u a" + m),
            "line 4: combination 'a' contains itself: 'a' -> 'b' -> 'a'");
  EXPECT_EQ(error_of("C N a 0 0 0 0 0 0 0 0 0 0\nM u a" + m), "line 2: combination 'a' contains itself: 'a' -> 'a'");
  EXPECT_EQ(error_of(ell + "M u e" + m), "line 2: member record (M) outside a combination");
  EXPECT_EQ(error_of(ell + "C N g 0 0 0 0 0 0 0 0 0 0\nM ^ e" + m), "line 3: member operator '^' is not u, - or +");
  EXPECT_EQ(error_of(ell + "C N g 0 0 0 0 0 0 0 0 0 0\nM u e 1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 0\n"),
            "line 3: placement matrix has 0 in element 15 (its homogeneous scale)");
  EXPECT_EQ(error_of(ell + "C N g 0 0 0 0 0 0 0 0 0 0\nM u e 1 0 0\n"),
            "line 3: member (M) record has 6 fields, expected 19 to 20");
  EXPECT_EQ(error_of("C X g 0 0 0 0 0 0 0 0 0 0\n"), "line 1: combination flag 'X' is not Y or N");
  EXPECT_EQ(error_of("C Y g 0 0 0 0 0 0 1 300 0 0\n"), "line 1: combination rgb: 300 is outside [0, 255]");
  EXPECT_EQ(error_of("t bot 1 1 0 3 1\n"), "line 1: unsupported record 't' (bag of triangles (bot))");
  EXPECT_EQ(error_of("A 21 ars 2 3 1 1\n"), "line 1: unsupported record 'A' (ARS solid)");
  EXPECT_EQ(error_of(ell + "plastic\n"), "line 2: unknown record 'plastic'");
  EXPECT_EQ(error_of("x 1 2 3\n"), "line 1: unknown record 'x'");
  EXPECT_EQ(error_of("I 1 v4"), "line 1: ident record (I) without its title line");
  EXPECT_EQ(error_of("n slab 1000000000\nn 0 0 1 1\n"),
            "line 1: arbn 'slab' announces 1000000000 planes, the file ends after 1");
  EXPECT_EQ(error_of("n slab 1\nn 0 0 0 1\n"), "line 2: arbn 'slab': the plane's normal is zero");
  EXPECT_EQ(error_of("w tube\n0 4 6 0 0 0\n"), "line 1: pipe 'tube' has no END_PIPE line");
  EXPECT_EQ(error_of("m 0 1 2 3 4\n"), "line 1: colour table (m) record has 6 fields, expected 7");
  EXPECT_EQ(error_of(" \n\t\n"), ": holds no BRL-CAD records (it is blank)");
  std::string wide = "S 20 a 8";
  for (int i = 0; i < 1000; ++i) wide += " 0";
  EXPECT_EQ(error_of(wide + "\n"), "line 1: solid (S) record has 1004 fields, expected 28");
}

// ------------------------------------------------------------------ v5

const std::string kV5 = R"(title {Test {nested} db}
units {in}
# a comment; put {x} ell is not read
put {b1} arb8 V1 {1 2 3} V2 {4 2 3} V3 {4 5 3} V4 {1 5 3} V5 {1 2 6} V6 {4 2 6} V7 {4 5 6} V8 {1 5 6}
put {c1} tgc V {0 0 0}  H {0 0 10}  A {3 0 0}  B {0 3 0}  C {1 0 0}  D {0 1 0}
put {r1} rec V {0 0 0} H {0 0 10} A {2 0 0} B {0 2 0} C {2 0 0} D {0 2 0}
put {e1} ell V {1 1 1} A {2 0 0} B {0 2 0} C {0 0 2}
put {s1} sph V {0 0 0} A {5 0 0} B {0 5 0} C {0 0 5}
put {t1} tor V {0 0 0} H {0 0 3} r_a 10 r_h {1}
put {p1} pipe V0 { 0 0 0 } O0 4 I0 2 R0 8 V1 { 0 0 20 } O1 4 I1 2 R1 8
put {n1} arbn N 2 P0 {0 0 2 4} P1 {0 0 -1 0}
put {h1} half N {0 0 -1} d -5
put {reg} comb region yes tree {u {- {l b1} {l c1 {1 0 0 10  0 1 0 20  0 0 1 30  0 0 0 1}}} {n {l e1} {l s1 {1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 0.5}}}}
attr set {reg} {region} {R} {region_id} {1001} {material_id} {5} {los} {100} {rgb} {50/48/60} {oshader} {plastic {re .02 sp 0.9}}
put {grp} comb region no tree {+ {l reg} {l t1}}
put {reg2} comb region yes tree {l p1}; attr set {reg2} {region_id} {42} {shader} {glass}
color 40 50 1 2 3
attr set {_GLOBAL} {regionid_colortable} {{60 70 7 8 9} {71 80 4 5 6}}
put {empty} comb region no tree {}
put {multi} comb region no \
  tree {u {l h1}
        {l n1}}
attr set {t1} {color} {1/2/3}
)";

TEST(BrlcadAsc, V5Solids) {
  const Database db = parse(kV5);
  EXPECT_EQ(db.format_version, 5);
  EXPECT_EQ(db.title, "Test {nested} db");
  ASSERT_EQ(db.solids.size(), 9u);
  EXPECT_EQ(db.solids.count("x"), 0u);  // commented out

  const Arb8& a = std::get<Arb8>(db.solids.at("b1").shape);  // absolute vertices in v5
  expect_vec(a.vertices[0], 1, 2, 3);
  expect_vec(a.vertices[6], 4, 5, 6);
  EXPECT_EQ(db.solids.at("b1").line, 4);

  const Tgc& c = std::get<Tgc>(db.solids.at("c1").shape);
  expect_vec(c.v, 0, 0, 0);
  expect_vec(c.h, 0, 0, 10);
  expect_vec(c.c, 1, 0, 0);
  EXPECT_STREQ(kind_name(db.solids.at("r1").shape), "tgc");  // rec: a tgc
  expect_vec(std::get<Tgc>(db.solids.at("r1").shape).d, 0, 2, 0);

  expect_vec(std::get<Ell>(db.solids.at("e1").shape).v, 1, 1, 1);
  EXPECT_STREQ(kind_name(db.solids.at("s1").shape), "ell");  // sph: an ell
  expect_vec(std::get<Ell>(db.solids.at("s1").shape).c, 0, 0, 5);

  const Tor& t = std::get<Tor>(db.solids.at("t1").shape);
  expect_vec(t.h, 0, 0, 1);  // made unit
  EXPECT_DOUBLE_EQ(t.r_a, 10.0);
  EXPECT_DOUBLE_EQ(t.r_h, 1.0);

  const Pipe& p = std::get<Pipe>(db.solids.at("p1").shape);
  ASSERT_EQ(p.points.size(), 2u);
  expect_vec(p.points[1].position, 0, 0, 20);
  EXPECT_DOUBLE_EQ(p.points[0].outer_diameter, 4.0);
  EXPECT_DOUBLE_EQ(p.points[0].inner_diameter, 2.0);
  EXPECT_DOUBLE_EQ(p.points[0].bend_radius, 8.0);

  const Arbn& n = std::get<Arbn>(db.solids.at("n1").shape);
  ASSERT_EQ(n.planes.size(), 2u);
  EXPECT_TRUE(n.planes[0].isApprox(Eigen::Vector4d(0, 0, 1, 2)));
  EXPECT_TRUE(n.planes[1].isApprox(Eigen::Vector4d(0, 0, -1, 0)));

  const HalfSpace& h = std::get<HalfSpace>(db.solids.at("h1").shape);
  expect_vec(h.normal, 0, 0, -1);
  EXPECT_DOUBLE_EQ(h.distance, -5.0);
}

TEST(BrlcadAsc, V5Combinations) {
  const Database db = parse(kV5);
  ASSERT_EQ(db.combinations.size(), 5u);
  const Combination& reg = db.combinations.at("reg");
  EXPECT_TRUE(reg.region);
  EXPECT_EQ(reg.line, 13);
  EXPECT_EQ(reg.region_id, 1001);
  EXPECT_EQ(reg.material_id, 5);
  EXPECT_EQ(reg.los, 100);
  EXPECT_EQ(reg.rgb, (Rgb{50, 48, 60}));
  EXPECT_EQ(reg.shader, "plastic");

  // {u {- b1 c1@(10,20,30)} {n e1 s1@scale 2}}
  const Tree* root = reg.tree.get();
  ASSERT_NE(root, nullptr);
  ASSERT_FALSE(root->is_leaf());
  EXPECT_EQ(root->op, BoolOp::union_op);
  ASSERT_FALSE(root->left->is_leaf());
  EXPECT_EQ(root->left->op, BoolOp::subtract);
  expect_leaf(root->left->left.get(), "b1");
  expect_leaf(root->left->right.get(), "c1");
  EXPECT_TRUE(root->left->left->matrix.isIdentity());
  Eigen::Matrix4d moved = Eigen::Matrix4d::Identity();
  moved.block<3, 1>(0, 3) = Eigen::Vector3d(10, 20, 30);
  EXPECT_TRUE(root->left->right->matrix.isApprox(moved));
  ASSERT_FALSE(root->right->is_leaf());
  EXPECT_EQ(root->right->op, BoolOp::intersect);  // n
  expect_leaf(root->right->right.get(), "s1");
  Eigen::Matrix4d scaled = Eigen::Matrix4d::Identity() * 2.0;
  scaled(3, 3) = 1.0;
  EXPECT_TRUE(root->right->right->matrix.isApprox(scaled)) << root->right->right->matrix;

  const Combination& grp = db.combinations.at("grp");
  EXPECT_FALSE(grp.region);
  ASSERT_FALSE(grp.tree->is_leaf());
  EXPECT_EQ(grp.tree->op, BoolOp::intersect);  // +
  expect_leaf(grp.tree->left.get(), "reg");

  const Combination& reg2 = db.combinations.at("reg2");
  EXPECT_EQ(reg2.region_id, 42);
  EXPECT_EQ(reg2.shader, "glass");
  EXPECT_FALSE(reg2.rgb);
  EXPECT_EQ(db.combinations.at("empty").tree, nullptr);
  EXPECT_EQ(db.combinations.at("multi").line, 20);
  EXPECT_EQ(depth(db.combinations.at("multi").tree.get()), 2u);

  // `color` and _GLOBAL's regionid_colortable both fill the table, in file order.
  ASSERT_EQ(db.colour_table.size(), 3u);
  EXPECT_EQ(db.colour_table[2].low, 71);
  EXPECT_EQ(db.colour_table[2].rgb, (Rgb{4, 5, 6}));
  EXPECT_EQ(db.colour_of(reg), (Rgb{50, 48, 60}));
  EXPECT_EQ(db.colour_of(reg2), (Rgb{1, 2, 3}));

  EXPECT_EQ(db.tops(), (std::vector<std::string>{"empty", "grp", "multi", "r1", "reg2"}));
}

TEST(BrlcadAsc, V5WordSeparators) {
  // Every Tcl white space separates words, form feed and vertical tab included (a
  // fuzzer found the reader looping on them); ';' separates commands.
  const Database db = parse("title\f{a b}\vc\nput {e}\tell V {0 0 0} A {1 0 0} B {0 1 0} C {0 0 1};units mm\r\n");
  EXPECT_EQ(db.title, "a b c");
  EXPECT_EQ(db.solids.count("e"), 1u);
  // Backslash escapes in bare words; a backslash ending the text stands for itself.
  EXPECT_EQ(parse("title a\\ b\\{c\\").title, "a b{c\\");
}

TEST(BrlcadAsc, V5Errors) {
  const std::string e = "put {e} ell V {0 0 0} A {1 0 0} B {0 1 0} C {0 0 1}\n";
  EXPECT_EQ(error_of("title {x}\nput {a} tor V {0 0 0\n"), "line 2: unbalanced braces: a '{' is never closed");
  EXPECT_EQ(error_of("title {x}\nput {a} tor V {0 0 0}}\n"), "line 2: extra characters after close-brace");
  EXPECT_EQ(error_of("title {x}\n}\n"), "line 2: unbalanced braces: a '}' without its '{'");
  EXPECT_EQ(error_of("title {x}\nput {a} rpc V {0 0 0}\n"), "line 2: unsupported primitive kind 'rpc' ('a')");
  EXPECT_EQ(error_of("put {a} tor V {0 0 0} H {0 0 1} r_a 2 r_h {1 2}\n"), "line 1: tor 'a' has 2 values, expected 1");
  EXPECT_EQ(error_of("put {a} tor V {0 0 0} H {0 0 1} r_a inf r_h 1\n"),
            "line 1: tor 'a': 'inf' is not a finite number");
  EXPECT_EQ(error_of("put {a} tgc V {0 0 0} H {0 0 1} A {1 0 0} B {0 1 0} C {1 0 0}\n"),
            "line 1: tgc 'a' lacks its key 'D'");
  EXPECT_EQ(error_of("put {a} ell V {0 0 0} A {1 0 0} B {0 1 0} C {0 0 1} Q {1}\n"), "line 1: ell has no key 'Q'");
  EXPECT_EQ(error_of("put {a} ell V {0 0 0} A\n"), "line 1: put: a key without its value (odd number of words)");
  EXPECT_EQ(error_of(e + e), "line 2: the name 'e' is defined twice");
  EXPECT_EQ(error_of(e + "put {g} comb region no tree {u {l e} {l f}}\n"),
            "line 2: 'g' refers to 'f', which is not defined");
  EXPECT_EQ(error_of("put {a} comb region no tree {l b}\nput {b} comb region no tree {- {l e} {l a}}\n" + e),
            "line 2: combination 'a' contains itself: 'a' -> 'b' -> 'a'");
  EXPECT_EQ(error_of(e + "put {g} comb region no tree {l e {1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 0}}\n"),
            "line 2: placement matrix has 0 in element 15 (its homogeneous scale)");
  EXPECT_EQ(error_of(e + "put {g} comb region no tree {l e {1 0 0}}\n"),
            "line 2: tree leaf matrix has 3 values, expected 16");
  EXPECT_EQ(error_of(e + "put {g} comb region no tree {^ {l e} {l e}}\n"),
            "line 2: comb 'g': tree operator '^' (xor, not) is not supported");
  EXPECT_EQ(error_of(e + "put {g} comb region no tree {u {l e} {l e} {l e}}\n"),
            "line 2: comb 'g': tree node has more than three elements");
  EXPECT_EQ(error_of(e + "put {g} comb region no tree {l e {" + std::string(kIdentity) + "} x}\n"),
            "line 2: comb 'g': tree node has more than three elements");
  EXPECT_EQ(error_of("put {a} tor V {0 0 0 1 2} H {0 0 1} r_a 2 r_h 1\n"), "line 1: tor 'a' has 5 values, expected 3");
  std::string many;
  for (int i = 0; i < 100; ++i) many += " 1";
  EXPECT_EQ(error_of("put {a} tor V {" + many + "} H {0 0 1} r_a 2 r_h 1\n"),
            "line 1: tor 'a' has more than 64 values, expected 3");
  EXPECT_EQ(error_of(e + "put {g} comb region no tree {u {l e}}\n"),
            "line 2: comb 'g': tree operation 'u' does not have two operands");
  EXPECT_EQ(error_of(e + "put {g} comb region no tree {u {l e} {l e}}}\n"),
            "line 2: extra characters after close-brace");
  EXPECT_EQ(error_of(e + "attr set {zz} {rgb} {1/2/3}\n"), "line 2: attr set on 'zz', which is not defined before it");
  EXPECT_EQ(error_of(e + "put {g} comb region no tree {l e}\nattr set {g} {rgb} {red}\n"),
            "line 3: colour 'red' is not r/g/b");
  EXPECT_EQ(error_of(e + "put {g} comb region no tree {l e}\nattr set {g} {region_id} {x1}\n"),
            "line 3: region_id: 'x1' is not an integer");
  EXPECT_EQ(error_of("title {x}\nkill {e}\n"), "line 2: unknown command 'kill'");
  EXPECT_EQ(error_of("put {n} arbn N 1 P3 {0 0 1 1}\n"), "line 1: arbn 'n': plane 'P3' is beyond N");
  EXPECT_EQ(error_of("put {p} pipe V0 {0 0 0} O0 4 I0 2\n"), "line 1: pipe 'p': point 0 lacks one of V, O, I, R");
  EXPECT_EQ(error_of("title {x}\n\n\nput {h} half N {0 0 0} d 1\n"), "line 4: half 'h': the plane's normal is zero");

  // 100,000 nested braces: refused at the depth limit, without recursion.
  const std::string deep =
      e + "put {g} comb region no tree {" + std::string(100000, '{') + std::string(100000, '}') + "}\n";
  EXPECT_EQ(error_of(deep), "line 2: comb 'g': tree is nested more than 10000 levels deep");
  std::string ok = e + "put {g} comb region no tree {";
  for (std::size_t i = 1; i < kMaxTreeDepth; ++i) ok += "u {l e} {";
  ok += "l e" + std::string(kMaxTreeDepth, '}') + "\n";
  EXPECT_EQ(depth(parse(ok).combinations.at("g").tree.get()), kMaxTreeDepth);
  // A cycle through a very long chain of combinations is found without recursion.
  std::string chain;
  for (int i = 0; i < 200000; ++i)
    chain += "put {c" + std::to_string(i) + "} comb region no tree {l c" + std::to_string(i + 1) + "}\n";
  chain += "put {c200000} comb region no tree {l c0}\n";
  const std::string cycle = error_of(chain);
  EXPECT_EQ(cycle.rfind("line 200001: combination 'c0' contains itself: 'c0' -> 'c1' -> 'c2' -> ", 0), 0u) << cycle;
  EXPECT_NE(cycle.find("-> ... (200001 combinations) -> 'c0'"), std::string::npos) << cycle;
}

TEST(BrlcadAsc, DeepTreeTeardown) {
  // A chain far deeper than recursive destruction could survive, both ways round.
  for (bool left_deep : {true, false}) {
    auto root = std::make_unique<Tree>();
    Tree* t = root.get();
    for (int i = 0; i < 200000; ++i) {
      std::unique_ptr<Tree>& child = left_deep ? t->left : t->right;
      child = std::make_unique<Tree>();
      t = child.get();
    }
    root.reset();
    EXPECT_EQ(root, nullptr);
  }
  // Move construction and assignment still work.
  Tree a;
  a.name = "x";
  Tree b(std::move(a));
  EXPECT_EQ(b.name, "x");
  Tree c;
  c.left = std::make_unique<Tree>();
  c = std::move(b);
  EXPECT_EQ(c.name, "x");
  EXPECT_TRUE(c.is_leaf());
}

// ------------------------------------------------------------------ the sample vehicles

struct Expected {
  const char* file;
  int version;
  std::size_t solids, arb8, tgc, ell, tor, pipe, half, combinations, regions, colours;
  std::vector<std::string> tops;
};

// Counted independently of the reader: solids = S records (v4) or `put` lines of a
// primitive kind (v5); regions = C records flagged other than N, or `comb region yes`;
// tops = names defined minus names in M records or {l name} leaves (awk, comm).
const std::vector<Expected>& expected_vehicles() {
  static const std::vector<Expected> kExpected = {
      {"m35",
       4,
       1128,
       597,
       480,
       18,
       32,
       0,
       1,
       950,
       941,
       1,
       {"all.g", "cab.g", "old.s79", "old.s82", "r682", "r683", "r684", "r685"}},
      {"ktank", 4, 106, 54, 48, 4, 0, 0, 0, 135, 120, 17, {"air", "computer", "engine", "g17", "tank"}},
      {"truck", 4, 182, 125, 41, 5, 11, 0, 0, 182, 179, 0, {"g1", "g2", "g4", "s165", "s177"}},
      {"tank_car", 4, 509, 265, 179, 10, 55, 0, 0, 134, 88, 5, {"GSI's_TANK_CAR", "tank_car", "track"}},
      {"havoc", 5, 2429, 713, 1508, 149, 59, 0, 0, 521, 305, 0, {"BRL-GSI_EFFORT", "havoc", "sun"}},
      {"toyjeep", 5, 270, 193, 60, 2, 0, 15, 0, 103, 61, 0, {"all"}},
      {"goliath", 5, 144, 80, 47, 1, 11, 5, 0, 71, 3, 0, {"Goliath.c", "SKchassis.c"}},
  };
  return kExpected;
}

std::string vehicle(const std::string& name) {
  return std::string(MODELVIEW_SHARED_DIR) + "/data/brlcad-vehicles/" + name + ".asc";
}

TEST(BrlcadAsc, SampleVehicleCounts) {
  if (!std::filesystem::is_directory(std::string(MODELVIEW_SHARED_DIR) + "/data/brlcad-vehicles"))
    GTEST_SKIP() << "no shared data";
  for (const Expected& x : expected_vehicles()) {
    SCOPED_TRACE(x.file);
    const auto start = std::chrono::steady_clock::now();
    const Database db = read_asc(vehicle(x.file));
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    EXPECT_LT(seconds, 1.0);
    EXPECT_EQ(db.format_version, x.version);
    EXPECT_EQ(db.solids.size(), x.solids);
    std::map<std::string, std::size_t> kinds;
    for (const auto& [name, s] : db.solids) ++kinds[kind_name(s.shape)];
    EXPECT_EQ(kinds["arb8"], x.arb8);
    EXPECT_EQ(kinds["tgc"], x.tgc);
    EXPECT_EQ(kinds["ell"], x.ell);
    EXPECT_EQ(kinds["tor"], x.tor);
    EXPECT_EQ(kinds["pipe"], x.pipe);
    EXPECT_EQ(kinds["half"], x.half);
    EXPECT_EQ(kinds["arbn"], 0u);
    EXPECT_EQ(db.combinations.size(), x.combinations);
    std::size_t regions = 0;
    for (const auto& [name, c] : db.combinations) regions += c.region;
    EXPECT_EQ(regions, x.regions);
    EXPECT_EQ(db.colour_table.size(), x.colours);
    EXPECT_EQ(db.tops(), x.tops);
  }
}

TEST(BrlcadAsc, SampleVehicleValues) {
  if (!std::filesystem::is_directory(std::string(MODELVIEW_SHARED_DIR) + "/data/brlcad-vehicles"))
    GTEST_SKIP() << "no shared data";
  const Database m35 = read_asc(vehicle("m35"));
  EXPECT_EQ(m35.title, "M35   2 1/2 ton truck");  // the title line, though it starts with 'M'
  // s1: vertex 1 (4581.3984375, -314.9599609375, 787.4001464844); 2 and 8 relative to it.
  const Arb8& s1 = std::get<Arb8>(m35.solids.at("s1").shape);
  expect_vec(s1.vertices[0], 4581.3984375, -314.9599609375, 787.4001464844, 1e-9);
  expect_vec(s1.vertices[1], 4581.3984375, -314.9599609375 + 660.4001464844, 787.4001464844, 1e-9);
  expect_vec(s1.vertices[7], 4581.3984375 + 35.80633544922, -314.9599609375, 787.4001464844 + 858.1923828125, 1e-9);
  const HalfSpace& half = std::get<HalfSpace>(m35.solids.at("half.s").shape);
  expect_vec(half.normal, 0, 0, 1);
  EXPECT_EQ(half.distance, 0.0);
  const Combination& r1 = m35.combinations.at("r1");  // C Y r1 7043 0 1 1 7 10 1 180 180 180 1 0 0
  EXPECT_TRUE(r1.region);
  EXPECT_EQ(r1.region_id, 7043);
  EXPECT_EQ(r1.material_id, 7);
  EXPECT_EQ(r1.los, 10);
  EXPECT_EQ(r1.rgb, (Rgb{180, 180, 180}));
  EXPECT_EQ(r1.shader, "plastic");
  expect_leaf(r1.tree.get(), "s1");

  // truck s30: TOR, H = (0, 152.3999938965, 0), A = (-28.84611701965, 0, 405.3749694824).
  const Database truck = read_asc(vehicle("truck"));
  const Tor& s30 = std::get<Tor>(truck.solids.at("s30").shape);
  expect_vec(s30.v, 8466.07421875, 939.799987793, 528.3200073242, 1e-9);
  expect_vec(s30.h, 0, 1, 0);
  EXPECT_NEAR(s30.r_h, 152.3999938965, 1e-9);
  EXPECT_NEAR(s30.r_a, std::hypot(28.84611701965, 405.3749694824), 1e-9);

  // ktank r1 (region id 100, no colour of its own) takes "m 0 100 199 80 150 230".
  const Database ktank = read_asc(vehicle("ktank"));
  EXPECT_FALSE(ktank.combinations.at("r1").rgb);
  EXPECT_EQ(ktank.colour_of(ktank.combinations.at("r1")), (Rgb{80, 150, 230}));

  const Database tank_car = read_asc(vehicle("tank_car"));  // shader name and argument lines
  EXPECT_EQ(tank_car.combinations.at("r.cradle2").shader, "plastic");
  EXPECT_EQ(tank_car.combinations.at("r.cradle2").rgb, (Rgb{204, 127, 50}));

  const Database havoc = read_asc(vehicle("havoc"));
  const Tor& c2 = std::get<Tor>(havoc.solids.at("t_s.lgear18.c2").shape);
  expect_vec(c2.v, 1576.190185547, -90.07594299316, 430, 1e-9);
  expect_vec(c2.h, 0, -1, 0, 1e-12);
  EXPECT_NEAR(c2.r_a, 92.45999145508, 1e-9);
  EXPECT_NEAR(c2.r_h, 5.520000457764, 1e-9);
  const Combination& ejector = havoc.combinations.at("30mm_ejector");  // {color} {190/190/225} {shader} {plastic}
  EXPECT_EQ(ejector.rgb, (Rgb{190, 190, 225}));
  EXPECT_EQ(ejector.shader, "plastic");
  EXPECT_EQ(ejector.region_id, -1);

  const Database toyjeep = read_asc(vehicle("toyjeep"));
  const Pipe& line = std::get<Pipe>(toyjeep.solids.at("bl_bl.s2").shape);
  ASSERT_EQ(line.points.size(), 20u);
  expect_vec(line.points[0].position, 917.575, 69.30296781659672, 384.0906851215146, 1e-9);
  EXPECT_NEAR(line.points[0].outer_diameter, 2.175017760987083, 1e-12);
  EXPECT_EQ(line.points[0].inner_diameter, 0.0);
  EXPECT_NEAR(line.points[0].bend_radius, 16.57125102854702, 1e-12);
  expect_vec(line.points[19].position, 449.2625, 50.8, 323.85, 1e-9);
  const Combination& box = toyjeep.combinations.at("comm_shifter_box.r");
  EXPECT_TRUE(box.region);
  EXPECT_EQ(box.region_id, 1009);
  EXPECT_EQ(box.material_id, 1);
  EXPECT_EQ(box.los, 100);
  EXPECT_EQ(box.rgb, (Rgb{255, 0, 255}));

  const Database goliath = read_asc(vehicle("goliath"));
  const Tree* gear = goliath.combinations.at("SKTRACKgear.s4_1_1_5").tree.get();
  expect_leaf(gear, "SKTRACKgear.s");
  EXPECT_DOUBLE_EQ(gear->matrix(0, 0), -0.5);
  EXPECT_DOUBLE_EQ(gear->matrix(0, 3), 0.0003075);
  EXPECT_DOUBLE_EQ(gear->matrix(2, 0), -0.866025);
  EXPECT_DOUBLE_EQ(gear->matrix(3, 3), 1.0);
  EXPECT_EQ(goliath.combinations.at("SKtable.c").shader, "stack");  // {stack {{camo ...} ...}}
}

}  // namespace
}  // namespace mv::brlcad
