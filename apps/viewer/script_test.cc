#include "apps/viewer/script.h"

#include <gtest/gtest.h>

#include "geometry/error.h"

namespace mv::viewer {
namespace {

TEST(Script, SplitsOnSemicolonsAndNewlinesAndSkipsComments) {
  const auto s = parse_script("az 30; run\n# a comment; quit\nwait ;; screenshot out.png # tail\nsave x.yaml overwrite");
  ASSERT_EQ(s.size(), 5u);
  EXPECT_EQ(s[0].verb, "az");
  ASSERT_EQ(s[0].args.size(), 1u);
  EXPECT_DOUBLE_EQ(number_arg(s[0], 0), 30.0);
  EXPECT_EQ(s[1].verb, "run");
  EXPECT_EQ(s[2].verb, "wait");  // "quit" was inside the comment
  EXPECT_EQ(s[3].verb, "screenshot");
  EXPECT_EQ(s[3].args.at(0), "out.png");
  EXPECT_EQ(s[4].args.size(), 2u);
  EXPECT_EQ(s[4].index, 5);
}

TEST(Script, RejectsUnknownVerbsWrongCountsAndNonNumbers) {
  EXPECT_THROW(parse_script("fly 3"), InputError);
  EXPECT_THROW(parse_script("poi 1 2"), InputError);
  EXPECT_THROW(parse_script("az thirty"), InputError);
  EXPECT_THROW(parse_script("quit now"), InputError);
  EXPECT_THROW(parse_script("el nan"), InputError);
  try {
    parse_script("run; az x", "demo.txt");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "demo.txt");
    EXPECT_EQ(e.key(), "command 2 (az)");
  }
}

TEST(Script, OptionalArgumentsAndWords) {
  EXPECT_EQ(parse_script("save a.yaml").at(0).args.size(), 1u);
  EXPECT_EQ(parse_script("fusion-depth auto").at(0).args.at(0), "auto");
  EXPECT_EQ(parse_script("scrub last").at(0).args.at(0), "last");
  EXPECT_THROW(parse_script("save"), InputError);
}

TEST(Script, RecognitionVerbs) {
  const auto s = parse_script("models builtin:apc,builtin:truck; recognize; wait; hypothesis 1 2");
  ASSERT_EQ(s.size(), 4u);
  EXPECT_EQ(s[0].args.at(0), "builtin:apc,builtin:truck");
  EXPECT_DOUBLE_EQ(number_arg(s[3], 1), 2.0);
  EXPECT_THROW(parse_script("hypothesis 1"), InputError);
  EXPECT_THROW(parse_script("hypothesis one 2"), InputError);
  EXPECT_THROW(parse_script("models"), InputError);
}

}  // namespace
}  // namespace mv::viewer
