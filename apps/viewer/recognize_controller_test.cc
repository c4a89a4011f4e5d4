#include "apps/viewer/recognize_controller.h"

#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "apps/viewer/test_frame.h"
#include "apps/viewer/viewer_model.h"

namespace mv::viewer {
namespace {

using Clock = std::chrono::steady_clock;

// Calls `tick` until `pred` or the timeout; returns pred().
template <class T, class P>
bool tick_until(T tick, P pred, double seconds = 600) {
  const auto t0 = Clock::now();
  while (!pred() && Clock::now() - t0 < std::chrono::duration<double>(seconds)) {
    tick();
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  tick();
  return pred();
}

struct Frame {
  Scene scene = load_scene(testing::simulated_scene());
  SceneData data = load_scene_data(scene);
};

// The simulated frame holds the APC at 100 m (W is its model frame); the library two built-ins.
const char* const kLibrary = "builtin:apc,builtin:truck";

// The run on the worker reports the candidates and every coregistration, and ends with
// what the same recognition gives called directly (it is deterministic).
TEST(RecognizeController, ReportsTheSearchAndEndsWithTheDirectCallsResult) {
  Frame f;
  RecognizeController c;
  c.start(f.scene, f.data, kLibrary, {});
  EXPECT_TRUE(c.active());
  ASSERT_TRUE(tick_until([&] { c.poll(); }, [&] { return !c.active(); }));
  ASSERT_EQ(c.state(), MatchState::done) << c.error();
  ASSERT_FALSE(c.events().empty());
  EXPECT_EQ(c.events().front().stage, RecognitionEvent::Stage::detected);
  int coregistered = 0;
  for (const RecognitionEvent& e : c.events()) coregistered += e.stage == RecognitionEvent::Stage::coregistered;
  EXPECT_GE(coregistered, 1);
  ASSERT_EQ(c.entries().size(), 2u);
  ASSERT_EQ(c.models().size(), 2u);

  const std::vector<ModelEntry> entries = model_library_entries(kLibrary);
  const std::vector<Model> models = load_library_models(entries, kLibrary);
  const Recognition direct = recognize_in_scene(f.scene, f.data, entries, models, {});
  const Recognition& r = *c.result();
  ASSERT_EQ(r.candidates.size(), direct.candidates.size());
  for (std::size_t k = 0; k < r.candidates.size(); ++k) {
    ASSERT_EQ(r.candidates[k].ranked.size(), direct.candidates[k].ranked.size());
    for (std::size_t i = 0; i < r.candidates[k].ranked.size(); ++i) {
      EXPECT_EQ(r.candidates[k].ranked[i].name, direct.candidates[k].ranked[i].name);
      EXPECT_DOUBLE_EQ(r.candidates[k].ranked[i].error, direct.candidates[k].ranked[i].error);
    }
  }
}

TEST(RecognizeController, ACancelEndsTheRunAndABadLibraryFailsNamingIt) {
  Frame f;
  RecognizeController c;
  c.start(f.scene, f.data, kLibrary, {});
  ASSERT_TRUE(tick_until([&] { c.poll(); }, [&] { return !c.events().empty() || !c.active(); }));
  c.cancel();
  ASSERT_TRUE(tick_until([&] { c.poll(); }, [&] { return !c.active(); }, 60));
  EXPECT_EQ(c.state(), MatchState::cancelled);
  ASSERT_TRUE(c.result().has_value());
  EXPECT_TRUE(c.result()->cancelled);

  c.start(f.scene, f.data, "builtin:apc,builtin:nope", {});
  ASSERT_TRUE(tick_until([&] { c.poll(); }, [&] { return !c.active(); }, 60));
  EXPECT_EQ(c.state(), MatchState::failed);
  EXPECT_NE(c.error().find("nope"), std::string::npos) << c.error();
  EXPECT_FALSE(c.result().has_value());
}

// The viewer: recognition replaces the scene's model in every display with the best
// hypothesis, at the truth's pose; another rank, or none, can be shown instead.
TEST(ViewerModel, RecognitionShowsTheBestHypothesisAndSwitchesBetweenThem) {
  ViewerModel m;
  ASSERT_TRUE(m.open(testing::simulated_scene())) << m.error();
  EXPECT_FALSE(m.run_recognize());  // no library named yet
  EXPECT_NE(m.error().find("library"), std::string::npos);
  m.clear_error();
  m.recognition_library = kLibrary;
  ASSERT_TRUE(m.run_recognize()) << m.error();
  EXPECT_TRUE(m.views().scene().models.empty());  // the data alone until the first fits
  ASSERT_TRUE(tick_until([&] { m.update(); }, [&] { return !m.recognition().active(); }));
  ASSERT_EQ(m.recognition().state(), MatchState::done) << m.error();
  EXPECT_TRUE(m.error().empty()) << m.error();

  const Recognition& r = *m.recognition().result();
  ASSERT_FALSE(r.candidates.empty());
  std::size_t apc = r.candidates.size();
  for (std::size_t k = 0; k < r.candidates.size(); ++k)
    if (r.candidates[k].verdict != MatchVerdict::no_match && r.candidates[k].ranked.front().name == "apc") apc = k;
  ASSERT_LT(apc, r.candidates.size()) << "the APC was not named";
  ASSERT_EQ(m.shown_hypotheses().size(), r.candidates.size());
  EXPECT_EQ(m.shown_hypotheses()[apc], 0);
  const auto shown_model = [&](const std::string& name) -> const ModelEntry* {
    for (const ModelEntry& e : m.views().scene().models)
      if (e.name == name) return &e;
    return nullptr;
  };
  const std::string apc_name = "apc-" + std::to_string(apc);
  const ModelEntry* shown = shown_model(apc_name);
  ASSERT_NE(shown, nullptr);
  EXPECT_LT(shown->world_from_model.translation.norm(), 0.5);  // the truth: W is the APC's own frame
  EXPECT_FALSE(m.views().scene().truth.has_value());

  ASSERT_GE(r.candidates[apc].ranked.size(), 2u);
  ASSERT_TRUE(m.show_hypothesis(apc, 1)) << m.error();
  EXPECT_EQ(shown_model(apc_name), nullptr);
  EXPECT_NE(shown_model(r.candidates[apc].ranked[1].name + "-" + std::to_string(apc)), nullptr);
  ASSERT_TRUE(m.show_hypothesis(apc, -1));
  EXPECT_EQ(m.views().scene().models.size(), static_cast<std::size_t>(std::count_if(
                                                 m.shown_hypotheses().begin(), m.shown_hypotheses().end(), [](int k) { return k >= 0; })));
  EXPECT_FALSE(m.show_hypothesis(apc, 7));
  EXPECT_FALSE(m.show_hypothesis(r.candidates.size(), 0));
}

}  // namespace
}  // namespace mv::viewer
