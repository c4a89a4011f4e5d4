// `modelview batch` as a user runs it (issue 17): a run killed with SIGKILL and run
// again finishes with the same result files as one that was never killed; MPI ranks
// (mpirun on this machine, --oversubscribe) give the single process's results byte for
// byte, also after a rank is killed and the job rerun; the report opens in headless
// Chromium with every image decoded; and bad input exits 2 naming the problem.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <regex>
#include <thread>

#include "apps/cli_test_support.h"

namespace {
using namespace mv_cli_test;
using Clock = std::chrono::steady_clock;

std::size_t lines_in(const std::string& path) {
  const std::string s = slurp(path);
  return static_cast<std::size_t>(std::count(s.begin(), s.end(), '\n'));
}

// Runs a shell line in `dir`, capturing its output and exit status.
Result run_shell(const TempDir& dir, const std::string& command) {
  const std::string out = dir.file("shell_out.txt"), err = dir.file("shell_err.txt");
  const int raw = std::system(("cd " + quote(dir.file("")) + " && " + command + " >" + quote(out) + " 2>" + quote(err)).c_str());
  Result r;
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  r.out = slurp(out);
  r.err = slurp(err);
  return r;
}

bool have(const char* program) { return std::system((std::string("command -v ") + program + " >/dev/null 2>&1").c_str()) == 0; }

// Starts `command` (a shell line) in `dir`, in its own process group; returns its pid.
pid_t start(const TempDir& dir, const std::string& command) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::setpgid(0, 0);
    if (::chdir(dir.file("").c_str()) != 0) ::_exit(127);
    ::execl("/bin/sh", "sh", "-c", (command + " >/dev/null 2>&1").c_str(), nullptr);
    ::_exit(127);
  }
  ::setpgid(pid, pid);
  return pid;
}

// Waits until the journal holds at least `lines` lines (or the process ended).
void wait_for_lines(const std::string& journal, std::size_t lines, pid_t pid) {
  const auto deadline = Clock::now() + std::chrono::seconds(120);
  int status = 0;
  while (Clock::now() < deadline && lines_in(journal) < lines && ::waitpid(pid, &status, WNOHANG) == 0)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
}

class BatchCli : public ::testing::Test {
 protected:
  TempDir dir;
  std::string reference;  // results.jsonl of an uninterrupted single-process run
  void SetUp() override {
    ASSERT_EQ(run(dir, "simulate --count 8 --out set").status, 0);
    const Result r = run(dir, "batch set --out ref --init perturb --threads 2 --no-report");
    ASSERT_EQ(r.status, 0) << r.err;
    reference = slurp(dir.file("ref/results.jsonl"));
    ASSERT_EQ(std::count(reference.begin(), reference.end(), '\n'), 8);
  }
};

TEST_F(BatchCli, AKilledRunRerunFinishesWithTheSameResults) {
  const pid_t pid = start(dir, "'" + std::string(MODELVIEW_EXE) + "' batch set --out res --init perturb --threads 1 --no-report");
  wait_for_lines(dir.file("res/journal.jsonl"), 3, pid);  // the header and two frames
  ::kill(-pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  const std::size_t kept = lines_in(dir.file("res/journal.jsonl"));
  ASSERT_GE(kept, 3u);
  ASSERT_LT(kept, 9u) << "the run finished before it was killed";
  const Result again = run(dir, "batch set --out res --init perturb --threads 2 --no-report");
  ASSERT_EQ(again.status, 0) << again.err;
  EXPECT_NE(again.out.find("(" + std::to_string(kept - 1) + " done before)"), std::string::npos) << again.out;
  EXPECT_EQ(lines_in(dir.file("res/journal.jsonl")), 9u);  // nothing twice
  EXPECT_EQ(slurp(dir.file("res/results.jsonl")), reference);
  EXPECT_EQ(slurp(dir.file("res/results.csv")), slurp(dir.file("ref/results.csv")));
  // A header and each frame's time, from both runs; the kill may fall between a frame's
  // record and its time (one frame runs at a time), which loses that time only.
  const std::size_t timed = lines_in(dir.file("res/timings.csv"));
  EXPECT_TRUE(timed == 8 || timed == 9) << timed;
}

TEST_F(BatchCli, MpiRanksGiveTheSingleProcessResultsAlsoAfterARankIsKilled) {
  if (!have("mpirun")) GTEST_SKIP() << "mpirun is not installed";
  // Under the sanitizer build: OpenMPI's plugins (MCA components it dlopens) keep
  // allocations until exit and MPI_Finalize unloads them, so LeakSanitizer can name no
  // module to suppress; the ranks run with leak detection off (memory errors still abort).
  // The shell appends it to whatever options the sanitizer run set (none: ignored).
  const std::string env = "ASAN_OPTIONS=\"${ASAN_OPTIONS:-}:detect_leaks=0\" ";
  const std::string mpirun = env + "mpirun --allow-run-as-root --oversubscribe -np ";
  const std::string batch = " '" + std::string(MODELVIEW_EXE) + "' batch set --init perturb --threads 1 --no-report --mpi --out ";
  for (const int ranks : {2, 3}) {
    const std::string out = "mpi" + std::to_string(ranks);
    const int raw = std::system(("cd " + quote(dir.file("")) + " && " + mpirun + std::to_string(ranks) + batch + out + " >/dev/null 2>&1").c_str());
    ASSERT_EQ(WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, 0) << ranks << " ranks";
    EXPECT_EQ(slurp(dir.file(out + "/results.jsonl")), reference) << ranks << " ranks";
    const std::string timings = slurp(dir.file(out + "/timings.jsonl"));
    EXPECT_NE(timings.find("\"rank\":1"), std::string::npos) << "rank 1 ran no frame";
  }
  // A worker rank killed mid-run: mpirun ends the job; the journal keeps what rank 0
  // received, and the same command run again finishes the rest.
  const pid_t pid = start(dir, env + "exec " + mpirun.substr(env.size()) + "2" + batch + "killed");  // exec: pid is mpirun's
  wait_for_lines(dir.file("killed/journal.jsonl"), 3, pid);
  // The ranks are mpirun's children (each in a process group of its own).
  const std::string ranks = dir.file("ranks.txt");
  std::system(("pgrep -P " + std::to_string(pid) + " > " + quote(ranks)).c_str());
  std::ifstream in(ranks);
  std::vector<pid_t> pids;
  for (pid_t p; in >> p;) pids.push_back(p);
  ASSERT_EQ(pids.size(), 2u) << "the ranks were not found";
  ::kill(pids.back(), SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  for (const pid_t p : pids) ::kill(p, SIGKILL);  // a rank mpirun left behind would hold the journal
  const std::size_t kept = lines_in(dir.file("killed/journal.jsonl"));
  EXPECT_LT(kept, 9u) << "the job finished before the rank was killed";
  const int raw = std::system(("cd " + quote(dir.file("")) + " && " + mpirun + "2" + batch + "killed >/dev/null 2>&1").c_str());
  ASSERT_EQ(WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, 0);
  EXPECT_EQ(lines_in(dir.file("killed/journal.jsonl")), 9u);
  EXPECT_EQ(slurp(dir.file("killed/results.jsonl")), reference);
  // Refused on rank 0 (other options than the journal's): every rank ends, status 2, saying why.
  const std::string other = " '" + std::string(MODELVIEW_EXE) + "' batch set --init pose --threads 1 --no-report --mpi --out killed";
  const Result refused = run_shell(dir, mpirun + "2" + other);
  EXPECT_EQ(refused.status, 2) << refused.err;
  EXPECT_NE(refused.err.find("another task or options"), std::string::npos) << refused.err;
  EXPECT_EQ(slurp(dir.file("killed/results.jsonl")), reference);  // nothing lost
}

// The report, with a frame whose scene names the wrong model (so it is among the worst,
// with a thumbnail) and one whose image is broken (a failed frame).
TEST_F(BatchCli, TheReportOpensInChromiumWithEveryImage) {
  if (!have("chromium")) GTEST_SKIP() << "chromium is not installed";
  std::string scene = slurp(dir.file("set/frame-0000/scene.yaml"));
  scene = std::regex_replace(scene, std::regex("builtin:apc"), "builtin:truck");
  dir.write("set/frame-0000/scene.yaml", scene);
  dir.write("set/frame-0003/color.png", "not a png");
  const Result r = run(dir, "batch set --out rep --init perturb");
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string html = slurp(dir.file("rep/report.html"));
  EXPECT_NE(html.find("Worst frames"), std::string::npos);
  EXPECT_NE(html.find("alt=\"frame-0000\""), std::string::npos) << "no thumbnail of the wrong-model frame";
  EXPECT_NE(html.find("frame-0003"), std::string::npos);  // the failed frame's row
  std::size_t n = 0;
  for (std::size_t at = html.find("<img"); at != std::string::npos; at = html.find("<img", at + 1)) ++n;
  ASSERT_GE(n, 8u);
  const std::string dom = dir.file("dom.html");
  const std::string cmd = "timeout 120 chromium --headless --no-sandbox --disable-gpu --dump-dom " +
                          quote("file://" + dir.file("rep/report.html")) + " > " + quote(dom) + " 2>/dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  const std::string loaded = "data-images-loaded=\"" + std::to_string(n) + "/" + std::to_string(n) + "\"";
  EXPECT_NE(slurp(dom).find(loaded), std::string::npos) << "expected " << loaded;
}

TEST_F(BatchCli, BadInputExitsTwoNamingTheProblem) {
  const Result missing = run(dir, "batch nowhere --out r");
  EXPECT_EQ(missing.status, 2);
  EXPECT_NE(missing.err.find("nowhere"), std::string::npos) << missing.err;
  const Result into_frame = run(dir, "batch set --out set/frame-0001");
  EXPECT_EQ(into_frame.status, 2);
  EXPECT_NE(into_frame.err.find("frame folder"), std::string::npos) << into_frame.err;
  const Result other = run(dir, "batch set --out ref --init pose --no-report");
  EXPECT_EQ(other.status, 2);
  EXPECT_NE(other.err.find("another task or options"), std::string::npos) << other.err;
  EXPECT_EQ(slurp(dir.file("ref/results.jsonl")), reference);  // nothing lost
  // A list file where batch would write its results: refused, the list kept.
  const std::string list = "../set/frame-0001\n";
  fs::create_directories(dir.file("rl"));
  dir.write("rl/results.csv", list);
  const Result onto_list = run(dir, "batch rl/results.csv --out rl --no-report");
  EXPECT_EQ(onto_list.status, 2);
  EXPECT_NE(onto_list.err.find("results.csv"), std::string::npos) << onto_list.err;
  EXPECT_NE(onto_list.err.find("is also an input"), std::string::npos) << onto_list.err;
  EXPECT_EQ(slurp(dir.file("rl/results.csv")), list);
  const Result no_models = run(dir, "batch set --out rr --task recognize");
  EXPECT_EQ(no_models.status, 2);
  EXPECT_NE(no_models.err.find("--models"), std::string::npos) << no_models.err;
}

}  // namespace
