#include "match/match_options.h"

#include <gtest/gtest.h>

#include <fstream>
#include <set>
#include <sstream>

#include "geometry/error.h"
#include "sensor/test_files.h"

namespace mv {
namespace {

using testing_files::catch_input_error;

TEST(MatchOptions, DefaultsAreValidAndEveryKeyIsUnique) {
  validate(MatchOptions{});
  std::set<std::string> keys;
  for (const auto& f : match_option_fields()) EXPECT_TRUE(keys.insert(f.key).second) << f.key;
  EXPECT_GE(keys.size(), 60u);
}

// The text of the options, read back key by key, gives the same options.
TEST(MatchOptions, TheOptionsTextReadsBackToTheSameOptions) {
  MatchOptions changed;
  set_match_option(changed, "coarse.blur_px", "2.5", "t");
  set_match_option(changed, "init", "perturb", "t");
  set_match_option(changed, "seed", "18446744073709551615", "t");
  set_match_option(changed, "range_stage.enabled", "false", "t");
  std::istringstream text(match_options_text(changed));
  MatchOptions read;
  std::string line;
  while (std::getline(text, line)) {
    if (line.empty() || line[0] == '#') continue;
    const std::size_t colon = line.find(": "), hash = line.find("  #");
    set_match_option(read, line.substr(0, colon), line.substr(colon + 2, hash - colon - 2), "t");
  }
  EXPECT_EQ(match_options_text(read), match_options_text(changed));
  EXPECT_EQ(read.coarse_blur_px, 2.5);
  EXPECT_EQ(read.init, MatchInit::perturb);
  EXPECT_EQ(read.seed, 18446744073709551615u);
  EXPECT_FALSE(read.range_stage);
}

TEST(MatchOptions, KeysReachTheFieldsTheyName) {
  MatchOptions o;
  set_match_option(o, "error.weights.range", "3", "t");
  set_match_option(o, "error.optical.gradient_upsample", "2", "t");
  set_match_option(o, "restarts.count", "0", "t");
  set_match_option(o, "offset_scan.flir_region", "off", "t");
  set_match_option(o, "error.edges.max_samples_per_edge", "64", "t");
  EXPECT_EQ(o.error.weights.range, 3);
  EXPECT_EQ(o.error.optical.gradient_upsample, 2);
  EXPECT_EQ(o.restarts, 0);
  EXPECT_FALSE(o.flir_region_scan);
  EXPECT_EQ(o.error.edges.max_samples_per_edge, 64);
}

TEST(MatchOptions, BadKeysAndValuesAreNamed) {
  MatchOptions o;
  const InputError unknown = catch_input_error([&] { set_match_option(o, "coarse.blurpx", "2", "opts.yaml"); });
  EXPECT_EQ(unknown.file(), "opts.yaml");
  EXPECT_EQ(unknown.key(), "coarse.blurpx");
  EXPECT_NE(unknown.problem().find("nearest: coarse.blur_px"), std::string::npos) << unknown.problem();
  EXPECT_EQ(catch_input_error([&] { set_match_option(o, "restarts.count", "11", "o"); }).problem(), "must be within [0, 10], got 11");
  EXPECT_EQ(catch_input_error([&] { set_match_option(o, "restarts.count", "1.5", "o"); }).problem(), "expected a whole number, got '1.5'");
  EXPECT_EQ(catch_input_error([&] { set_match_option(o, "coarse.blur_px", "nan", "o"); }).problem(), "expected a finite number, got 'nan'");
  EXPECT_EQ(catch_input_error([&] { set_match_option(o, "range_stage.enabled", "maybe", "o"); }).problem(), "expected true or false, got 'maybe'");
  EXPECT_EQ(catch_input_error([&] { set_match_option(o, "seed", "-1", "o"); }).problem(), "expected a whole number, got '-1'");
  MatchOptions bad;
  bad.error.range.footprint_samples = 0;
  EXPECT_EQ(catch_input_error([&] { validate(bad, "v"); }).key(), "error.range.footprint_samples");
  MatchOptions none;
  none.error.weights = {0, 0, 0};
  EXPECT_EQ(catch_input_error([&] { validate(none, "v"); }).key(), "error.weights");
}

}  // namespace
}  // namespace mv

namespace mv {
namespace {

// docs/matching.md's options table names every key with its default, so it stays true.
TEST(MatchOptions, TheDocumentationListsEveryKeyWithItsDefault) {
  std::ifstream in(std::string(MODELVIEW_SOURCE_DIR) + "/docs/matching.md");
  std::stringstream doc;
  doc << in.rdbuf();
  const MatchOptions defaults;
  for (const auto& f : match_option_fields())
    EXPECT_NE(doc.str().find("| `" + f.key + "` | " + f.get(defaults) + " |"), std::string::npos) << f.key;
}

}  // namespace
}  // namespace mv
