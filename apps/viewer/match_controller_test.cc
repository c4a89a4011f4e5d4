#include "apps/viewer/match_controller.h"

#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "apps/viewer/test_frame.h"

namespace mv::viewer {
namespace {

using Clock = std::chrono::steady_clock;

// Polls until `pred` or the timeout; returns pred().
template <class P>
bool poll_until(MatchController& c, P pred, double seconds = 600) {
  const auto t0 = Clock::now();
  while (!pred() && Clock::now() - t0 < std::chrono::duration<double>(seconds)) {
    c.poll();
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  c.poll();
  return pred();
}

struct Frame {
  Scene scene = load_scene(testing::simulated_scene());
  SceneData data = load_scene_data(scene);
};

TEST(MatchController, PauseHoldsTheSearchAndStepLetsOneStepThrough) {
  Frame f;
  MatchController c;
  MatchOptions o;
  o.init = MatchInit::perturb;
  c.start(f.scene, f.data, o, /*start_paused=*/true);
  ASSERT_TRUE(poll_until(c, [&] { return c.trace().size() >= 1; }));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  c.poll();
  EXPECT_EQ(c.trace().size(), 1u);  // held at the start step
  EXPECT_EQ(c.state(), MatchState::paused);
  c.step();
  ASSERT_TRUE(poll_until(c, [&] { return c.trace().size() >= 2 || !c.active(); }));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  c.poll();
  if (c.active()) {
    EXPECT_EQ(c.trace().size(), 2u);  // exactly one more
  }
  c.resume();
  ASSERT_TRUE(poll_until(c, [&] { return !c.active(); }, 900));
  EXPECT_EQ(c.state(), MatchState::done) << c.error();
  ASSERT_TRUE(c.result());
  EXPECT_GT(c.trace().size(), 2u);
  // Nothing lost at the end: the last step delivered is the refined rig.
  EXPECT_NEAR((c.trace().back().platform_from_world.translation - c.result()->rig.platform_from_world().translation).norm(),
              0, 1e-9);
}

TEST(MatchController, CancelWhilePausedEndsTheRunWithoutHanging) {
  Frame f;
  MatchController c;
  MatchOptions o;
  o.init = MatchInit::perturb;
  c.start(f.scene, f.data, o, true);
  ASSERT_TRUE(poll_until(c, [&] { return !c.trace().empty(); }));
  c.cancel();
  ASSERT_TRUE(poll_until(c, [&] { return !c.active(); }, 300));
  EXPECT_EQ(c.state(), MatchState::cancelled);
  // And destroying a paused run joins cleanly (the destructor releases the sink).
  MatchController d;
  d.start(f.scene, f.data, o, true);
  ASSERT_TRUE(poll_until(d, [&] { return !d.trace().empty(); }));
}

TEST(MatchController, AFailingRunReportsItsError) {
  Frame f;
  f.data.images.clear();
  f.data.ranges.clear();  // nothing to match
  MatchController c;
  c.start(f.scene, f.data, MatchOptions{});
  ASSERT_TRUE(poll_until(c, [&] { return !c.active(); }, 300));
  EXPECT_EQ(c.state(), MatchState::failed);
  EXPECT_FALSE(c.error().empty());
}

}  // namespace
}  // namespace mv::viewer
