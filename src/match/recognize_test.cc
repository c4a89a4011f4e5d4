// match/recognize_test.cc
#include "match/recognize.h"
#include "match/recognize_frame.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <mutex>
#include <numbers>
#include <thread>

#include "geometry/error.h"
#include "io/kitti_scene.h"
#include "model/builtin.h"
#include "sim/kitti_frame.h"
#include "testing/sim_kitti_cloud.h"
#include "sim/simulate.h"
#include "testing/sim_match_inputs.h"

namespace mv {
namespace {

using Frame = SimulatedKittiCloud;

Frame simulate(const std::vector<std::pair<const char*, KittiPlacement>>& vehicles, std::uint64_t seed) {
  return simulate_kitti_cloud(vehicles, seed);
}

struct Library {
  std::vector<Model> models;
  std::vector<LibraryModel> entries;
};

Library builtins() {
  Library l;
  for (const std::string& n : builtin_model_names()) l.models.push_back(builtin_model(n));
  for (std::size_t i = 0; i < l.models.size(); ++i) l.entries.push_back({builtin_model_names()[i], &l.models[i]});
  return l;
}

// The candidate nearest a true pose (horizontal distance of the centres), or null.
const RecognizedCandidate* nearest(const Recognition& r, const Rigid3& truth, double within_m) {
  const RecognizedCandidate* best = nullptr;
  double d_best = within_m;
  for (const RecognizedCandidate& c : r.candidates) {
    const double d = std::hypot(c.detection.centre.x() - truth.translation.x(), c.detection.centre.z() - truth.translation.z());
    if (d < d_best) d_best = d, best = &c;
  }
  return best;
}

// Each vehicle the lidar sees well is found and named as the model it is, at its pose
// within the lidar fit's success rule (0.3 m, 5 degrees, or the same turned 180
// degrees: a verdict of "ambiguous" says so), with no pose given. The library is every
// built-in, so each vehicle has the other two as distractors.
TEST(Recognize, NamesEachVehicleAtItsPose) {
  const Frame f = simulate({{"apc", {14, 4, 0.6, ""}}, {"truck", {20, -5, 2.2, ""}}}, 31);
  const Library lib = builtins();
  const Recognition r = recognize_in_points(f.cloud, Eigen::Vector3d::Zero(), lib.entries);
  int named = 0;
  for (const RecognizedCandidate& c : r.candidates) named += c.verdict != MatchVerdict::no_match;
  EXPECT_EQ(named, 2);  // the two vehicles, and no tree or rock
  for (const KittiVehicleTruth& v : f.frame.vehicles) {
    ASSERT_GE(v.lidar_points, 300u) << v.name;
    const RecognizedCandidate* c = nearest(r, v.world_from_model, 2.0);
    ASSERT_NE(c, nullptr) << v.name;
    ASSERT_FALSE(c->ranked.empty());
    EXPECT_EQ(c->ranked.front().name, v.name);
    EXPECT_NE(c->verdict, MatchVerdict::no_match) << c->reason;
    const GroundPoseError e = ground_pose_error(c->ranked.front().world_from_model, v.world_from_model);
    EXPECT_LT(e.centre_m, 0.3) << v.name;
    EXPECT_TRUE(e.heading_deg < 5 || (e.heading_deg > 175 && c->verdict == MatchVerdict::ambiguous)) << v.name << " " << e.heading_deg;
  }
  EXPECT_NE(r.verdict, MatchVerdict::no_match);
}

// The monitor hears the candidates once and every fit as it ends: as many fit events as
// the run counts fits, each refined event's error is the error its hypothesis ranks
// with, and the events' counts end at their totals.
TEST(Recognize, TheMonitorHearsEveryFitAndACancelStopsTheRun) {
  const Frame f = simulate({{"apc", {15, 3, 0.8, ""}}}, 32);
  const Library lib = builtins();
  std::mutex mutex;
  std::vector<RecognitionEvent> events;
  RecognitionMonitor monitor;
  monitor.on_event = [&](const RecognitionEvent& e) {
    std::lock_guard lock(mutex);
    events.push_back(e);
  };
  const Recognition r = recognize_in_points(f.cloud, Eigen::Vector3d::Zero(), lib.entries, {}, {}, monitor);
  ASSERT_FALSE(events.empty());
  EXPECT_EQ(events.front().stage, RecognitionEvent::Stage::detected);
  EXPECT_EQ(events.front().detections.size(), r.candidates.size());
  int fits = 0, screened = 0, refined = 0;
  for (const RecognitionEvent& e : events) {
    if (e.stage == RecognitionEvent::Stage::detected) continue;
    ++fits;
    int& last = e.stage == RecognitionEvent::Stage::screened ? screened : refined;
    last = std::max(last, e.done);
    EXPECT_LE(e.done, e.total);
    ASSERT_LT(e.candidate, r.candidates.size());
    if (e.stage != RecognitionEvent::Stage::refined) continue;
    bool found = false;
    for (const RecognitionHypothesis& h : r.candidates[e.candidate].ranked)
      if (h.refined && h.model == e.model) {
        found = true;
        EXPECT_DOUBLE_EQ(h.error, e.error) << h.name;
      }
    // A refined model ranked below top_k is left out of the list; the apc's own is not.
    if (lib.entries[e.model].name == "apc" && r.candidates[e.candidate].verdict != MatchVerdict::no_match) EXPECT_TRUE(found);
  }
  EXPECT_EQ(fits, r.fits);
  EXPECT_EQ(screened + refined, r.fits);  // the last event of each stage counts all of it
  EXPECT_FALSE(r.cancelled);

  // Cancelled at the first fit's end: the fits in flight finish, no other starts.
  std::atomic<bool> cancel{false};
  RecognitionMonitor stopper;
  stopper.cancel = &cancel;
  stopper.on_event = [&](const RecognitionEvent& e) {
    if (e.stage != RecognitionEvent::Stage::detected) cancel = true;
  };
  const Recognition c = recognize_in_points(f.cloud, Eigen::Vector3d::Zero(), lib.entries, {}, {}, stopper);
  EXPECT_TRUE(c.cancelled);
  EXPECT_EQ(c.candidates.size(), r.candidates.size());
  EXPECT_GE(c.fits, 1);
  EXPECT_LE(c.fits, 2 * static_cast<int>(std::thread::hardware_concurrency()));
  EXPECT_LT(c.fits, r.fits);
  for (const RecognizedCandidate& k : c.candidates)
    for (const RecognitionHypothesis& h : k.ranked) EXPECT_FALSE(h.refined);  // the refine never started
}

// The same frame without the vehicles' returns (its trees, rocks and ground only): no
// vehicle is named.
TEST(Recognize, AFrameWithoutVehiclesIsNoMatch) {
  const Frame f = simulate({{"apc", {14, 4, 0.6, ""}}, {"truck", {20, -5, 2.2, ""}}}, 31);
  std::vector<Eigen::Vector3f> clutter;
  for (std::size_t i = 0; i < f.cloud.size(); ++i) {
    bool vehicle = false;
    for (std::size_t k = 0; k < f.frame.vehicles.size(); ++k) vehicle |= f.frame.cloud_object_ids[i] == static_cast<int>(k) + 1;
    if (!vehicle) clutter.push_back(f.cloud[i]);
  }
  ASSERT_LT(clutter.size() + 600, f.cloud.size());  // the vehicles' returns are gone
  const Library lib = builtins();
  const Recognition r = recognize_in_points(clutter, Eigen::Vector3d::Zero(), lib.entries);
  EXPECT_EQ(r.verdict, MatchVerdict::no_match);
  for (const RecognizedCandidate& c : r.candidates) EXPECT_EQ(c.verdict, MatchVerdict::no_match) << c.reason;
}

TEST(Recognize, BadInputIsAnInputError) {
  const Library lib = builtins();
  EXPECT_THROW(recognize_in_points({}, Eigen::Vector3d::Zero(), {}), InputError);
  RecognizeOptions o;
  o.refine = 0;
  EXPECT_THROW(recognize_in_points({}, Eigen::Vector3d::Zero(), lib.entries, o), InputError);
  o = {};
  o.screen_tau_m.clear();
  EXPECT_THROW(o.validate(), InputError);
  // Junk points: no candidate, no crash.
  const std::vector<Eigen::Vector3f> junk(50, Eigen::Vector3f(NAN, 1, INFINITY));
  EXPECT_TRUE(recognize_in_points(junk, Eigen::Vector3d::Zero(), lib.entries).candidates.empty());
}

// The paper's rig: a tank at 70 m among the simulator's terrain and clutter, found in the
// LADAR image, its two best range hypotheses coregistered with colour, FLIR and LADAR:
// the tank is named, at its pose within the coregistration's success rule (0.5 m, 3 deg),
// and no other candidate is named.
TEST(Recognize, OnThePapersRigTheCoregistrationNamesTheVehicle) {
  SimOptions o;
  o.vehicles[0].builtin = "tank";
  o.range_m = 70;
  o.heading_rad = 0.9;
  o.seed = 12;
  const SimFrame f = simulate_frame(o);
  const Library lib = builtins();
  FrameRecognitionOptions fo;
  fo.coregister = 2;
  const FrameRecognition r = recognize_frame(match_inputs_from_sim(f), lib.entries, fo);
  const CoregisteredHypothesis* named = nullptr;
  for (std::size_t c = 0; c < r.range.candidates.size(); ++c)
    if (!r.coregistered[c].empty() && r.verdicts[c] != MatchVerdict::no_match) {
      ASSERT_EQ(named, nullptr) << "a second candidate named: " << r.coregistered[c].front().name;
      named = &r.coregistered[c].front();
    }
  ASSERT_NE(named, nullptr) << r.range.candidates.size() << " candidates";
  EXPECT_EQ(named->name, "tank");
  const GroundPoseError e = ground_pose_error(named->world_from_model, f.world_from_model[0]);
  EXPECT_LT(e.centre_m, 0.5);
  EXPECT_LT(e.heading_deg, 3.0);
}

}  // namespace
}  // namespace mv
