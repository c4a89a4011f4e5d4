// Whole-result atomicity (issue 11): real `modelview` processes killed with SIGKILL at
// random moments, then what they left is checked.
//   simulate into an existing frame folder: the folder holds the old frame or the new
//     one, every file of one of them and nothing of the other;
//   match --out R --trace T: the trace is put in place before the result, so a result
//     on disk always has its own run's trace beside it (the trace's last step is the
//     result's pose);
// and temporaries of killed runs never block a later run nor pile up.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <map>
#include <random>
#include <thread>

#include "apps/cli_test_support.h"
#include "geometry/file_io.h"
#include "match/trace.h"
#include "scene/scene.h"

namespace {
using namespace mv_cli_test;
using Clock = std::chrono::steady_clock;

constexpr int kTrials = 20;

// Runs `modelview args...` in `dir`; kills it with SIGKILL after `kill_after` unless it
// ended first. Returns true when it was killed.
bool run_and_kill(const TempDir& dir, const std::vector<std::string>& args, std::chrono::microseconds kill_after) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    if (::chdir(dir.file("").c_str()) != 0) ::_exit(127);
    std::FILE* null = std::fopen("/dev/null", "w");
    ::dup2(::fileno(null), 1);
    ::dup2(::fileno(null), 2);
    std::vector<char*> argv{const_cast<char*>(MODELVIEW_EXE)};
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(MODELVIEW_EXE, argv.data());
    ::_exit(127);
  }
  const auto deadline = Clock::now() + kill_after;
  int status = 0;
  while (Clock::now() < deadline) {
    if (::waitpid(pid, &status, WNOHANG) == pid) return false;
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  ::kill(pid, SIGKILL);
  ::waitpid(pid, &status, 0);
  return WIFSIGNALED(status);
}

std::chrono::microseconds timed_run(const TempDir& dir, const std::string& args) {
  const auto start = Clock::now();
  const Result r = run(dir, args);
  EXPECT_EQ(r.status, 0) << args << ": " << r.err;
  return std::chrono::duration_cast<std::chrono::microseconds>(Clock::now() - start);
}

std::map<std::string, std::string> folder_files(const fs::path& dir) {
  std::map<std::string, std::string> files;
  if (!fs::is_directory(dir)) return files;
  for (const auto& e : fs::directory_iterator(dir)) files[e.path().filename().string()] = slurp(e.path().string());
  return files;
}

std::vector<std::string> temporaries_in(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir))
    if (mv::is_temporary_name(e.path().filename().string())) names.push_back(e.path().filename().string());
  return names;
}

TEST(KilledRuns, SimulateLeavesTheOldFrameOrTheNewNeverAMix) {
  TempDir dir;
  // The two frames a trial may leave: seed 1 and seed 2 of the same vehicle.
  const auto full = timed_run(dir, "simulate --out ref1 --seed 1");
  timed_run(dir, "simulate --out ref2 --seed 2");
  const std::map<std::string, std::string> ref[2] = {folder_files(dir.file("ref1")), folder_files(dir.file("ref2"))};
  ASSERT_FALSE(ref[0].empty());
  ASSERT_NE(ref[0].at("color.png"), ref[1].at("color.png"));
  fs::copy(dir.file("ref1"), dir.file("F"));
  std::mt19937 rng(11);
  std::uniform_int_distribution<long> when(0, full.count() * 3);  // runs vary: the machine may be busy
  int state = 0, killed = 0, replaced = 0;
  for (int trial = 0; trial < kTrials; ++trial) {
    const int next = 1 - state;
    killed += run_and_kill(dir, {"simulate", "--out", "F", "--seed", std::to_string(next + 1)}, std::chrono::microseconds(when(rng)));
    // Scene files name the frame's own folder-relative files, so they compare equal too.
    const auto left = folder_files(dir.file("F"));
    const bool old_frame = left == ref[state], new_frame = left == ref[next];
    ASSERT_TRUE(old_frame || new_frame) << "trial " << trial << ": a mixed or incomplete frame (" << left.size() << " files)";
    if (new_frame) {
      state = next;
      ++replaced;
    }
    EXPECT_LE(temporaries_in(dir.file("")).size(), 1u) << "trial " << trial << ": temporaries pile up";
  }
  std::cout << "simulate: " << killed << " of " << kTrials << " runs killed, " << replaced << " replaced the frame\n";
  EXPECT_GE(killed, kTrials / 4) << "the kill times should fall inside many runs";
  EXPECT_GE(replaced, 1) << "some runs should finish";
  // A killed run's temporary does not block the next run, which removes it.
  timed_run(dir, "simulate --out F --seed 1");
  EXPECT_EQ(folder_files(dir.file("F")), ref[0]);
  EXPECT_TRUE(temporaries_in(dir.file("")).empty());
  // Into a new folder: nothing, or the whole frame.
  for (int trial = 0; trial < 5; ++trial) {
    fs::remove_all(dir.file("N"));
    run_and_kill(dir, {"simulate", "--out", "N", "--seed", "1"}, std::chrono::microseconds(when(rng)));
    const auto left = folder_files(dir.file("N"));
    EXPECT_TRUE(left.empty() || left == ref[0]) << "trial " << trial << ": " << left.size() << " files";
    EXPECT_TRUE(!fs::exists(dir.file("N")) || !left.empty()) << "an empty folder was left";
  }
}

TEST(KilledRuns, MatchResultAlwaysHasItsOwnTraceBesideIt) {
  TempDir dir;
  timed_run(dir, "simulate --out F --seed 3");
  // A short search (one start, no offset scan): the property is the order of the writes,
  // not the search, and the sanitizer build runs it 20 times.
  const std::string quick = " --set restarts.count=0 --set range_stage.restarts=0 --set offset_scan.enabled=false"
                            " --set fine.from_range_stage=false";
  const auto full = timed_run(dir, "match F/scene.yaml --init perturb --seed 1 --out probe.yaml --trace probe.jsonl" + quick);
  std::mt19937 rng(12);
  std::uniform_int_distribution<long> when(0, full.count() * 3);  // runs vary: the machine may be busy
  int killed = 0, results = 0;
  for (int trial = 0; trial < kTrials; ++trial) {
    // From nothing, so that whatever is left is this run's (temporaries stay, to pile up if they would).
    fs::remove(dir.file("R.yaml"));
    fs::remove(dir.file("T.jsonl"));
    killed += run_and_kill(dir, {"match", "F/scene.yaml", "--init", "perturb", "--seed", std::to_string(trial + 1), "--out", "R.yaml",
                                 "--trace", "T.jsonl", "--set", "restarts.count=0", "--set", "range_stage.restarts=0", "--set",
                                 "offset_scan.enabled=false", "--set", "fine.from_range_stage=false"},
                           std::chrono::microseconds(when(rng)));
    if (!fs::exists(dir.file("R.yaml"))) continue;
    ++results;
    ASSERT_TRUE(fs::exists(dir.file("T.jsonl"))) << "trial " << trial << ": a result without its trace";
    const mv::Scene result = mv::load_scene(dir.file("R.yaml"));
    const std::vector<mv::TraceStep> steps = mv::load_trace(dir.file("T.jsonl"));
    ASSERT_FALSE(steps.empty());
    EXPECT_TRUE(steps.back().platform_from_world.is_approx(result.platform_from_world, 1e-9))
        << "trial " << trial << ": the trace beside the result is another run's";
    EXPECT_LE(temporaries_in(dir.file("")).size(), 2u) << "trial " << trial << ": temporaries pile up";
  }
  std::cout << "match: " << killed << " of " << kTrials << " runs killed, " << results << " trials left a result\n";
  EXPECT_GE(killed, kTrials / 4);
  EXPECT_GE(results, 1) << "some runs should finish";
  timed_run(dir, "match F/scene.yaml --init perturb --seed 1 --out R.yaml --trace T.jsonl" + quick);
  EXPECT_TRUE(temporaries_in(dir.file("")).empty());
}

}  // namespace
