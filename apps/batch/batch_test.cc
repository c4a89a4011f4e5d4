// The batch's parts on their own: the data set listing, the journal's torn tails and
// refusals, CSV fields, and a whole run whose result files do not depend on how many
// threads ran it.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "apps/batch/batch_runner.h"
#include "apps/batch/dataset.h"
#include "apps/batch/journal.h"
#include "apps/batch/report.h"
#include "apps/batch/results.h"
#include "geometry/error.h"
#include "sim/frame_directory.h"
#include "sim/simulate.h"

namespace mv::batch {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

struct Dir {
  fs::path path = fs::temp_directory_path() / ("mv_batch_test_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) +
                                               "_" + std::to_string(::getpid()));
  Dir() {
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~Dir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  std::string write(const std::string& name, const std::string& text) const {
    fs::create_directories((path / name).parent_path());
    std::ofstream(path / name, std::ios::binary) << text;
    return (path / name).string();
  }
};

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(Dataset, FrameFoldersAndSceneFilesInNameOrderOrAListsOrder) {
  Dir d;
  d.write("set/b/scene.yaml", "x");
  d.write("set/a.yaml", "x");
  d.write("set/c/notes.txt", "not a frame");  // a folder without scene.yaml is no frame
  d.write("set/z.txt", "neither");
  const auto frames = list_dataset((d.path / "set").string());
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_EQ(frames[0].id, "a.yaml");
  EXPECT_EQ(frames[1].id, "b");
  EXPECT_EQ(frames[1].scene, (d.path / "set/b/scene.yaml").string());

  const std::string list = d.write("list.txt", "# two frames\n set/b  \n\nset/a.yaml # the other\n");
  const auto listed = list_dataset(list);
  ASSERT_EQ(listed.size(), 2u);
  EXPECT_EQ(listed[0].id, "set/b");
  EXPECT_EQ(listed[1].id, "set/a.yaml");

  EXPECT_THROW(list_dataset(d.write("twice.txt", "set/b\nset/b\n")), InputError);
  EXPECT_THROW(list_dataset(d.write("missing.txt", "set/nothing\n")), InputError);
  EXPECT_THROW(list_dataset(d.write("empty.txt", "# nothing\n")), InputError);
  EXPECT_THROW(list_dataset((d.path / "nowhere").string()), InputError);
  try {
    list_dataset(d.write("bad.txt", "set/a.yaml\nset/c\n"));
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "line 2");  // names the line
  }
}

TEST(Journal, ATornTailIsCutAndTheRunGoesOnWhereItStopped) {
  Dir d;
  const std::string path = (d.path / "journal.jsonl").string();
  const json header = {{"task", "match"}};
  {
    Journal j(path, header);
    EXPECT_TRUE(j.done().empty());
    j.append({{"id", "a"}, {"status", "ok"}});
    j.append({{"id", "b"}, {"status", "failed"}});
    // A second writer on the same journal is refused while this one holds it.
    EXPECT_THROW(Journal(path, header), InputError);
  }
  {
    std::ofstream(path, std::ios::app | std::ios::binary) << "{\"id\":\"c\",\"sta";  // killed mid-write
  }
  {
    Journal j(path, header);
    EXPECT_EQ(j.done().size(), 2u);
    EXPECT_TRUE(j.done().contains("a") && j.done().contains("b"));
    j.append({{"id", "c"}, {"status", "ok"}});
  }
  const std::string text = slurp(path);
  EXPECT_EQ(text, header.dump() + "\n{\"id\":\"a\",\"status\":\"ok\"}\n{\"id\":\"b\",\"status\":\"failed\"}\n{\"id\":\"c\",\"status\":\"ok\"}\n");
  // Another task's results are not mixed in; a damaged middle line is an error, named.
  EXPECT_THROW(Journal(path, json{{"task", "recognize"}}), InputError);
  d.write("damaged.jsonl", header.dump() + "\n{\"id\":\"a\"}\nnot json\n{\"id\":\"b\"}\n");
  try {
    Journal((d.path / "damaged.jsonl").string(), header);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "line 3");
  }
}

TEST(Results, CsvFieldsAreQuotedWhereTheyNeedIt) {
  const json r = {{"id", "a,b"},
                  {"frame", 7},
                  {"status", "failed"},
                  {"error", "x.yaml: \"bad\"\nline"},
                  {"meta", {{"range_m", 120.5}}}};
  const std::string row = csv_rows(r, BatchTask::recognize);
  // frame, id, status, verdict, candidates, named, vehicle, detected, named, right, errors x2, range, heading, time, error
  EXPECT_EQ(row, "7,\"a,b\",failed,,,,,,,,,,120.5,,,\"x.yaml: \"\"bad\"\"\nline\"\n");
  const std::string header = csv_header(BatchTask::recognize);
  EXPECT_EQ(std::count(header.begin(), header.end(), ','), 15);
}

// Six simulated frames (one with a broken image): run with two threads, then again in
// another folder with one; the result files are the same bytes, every frame is in the
// data set's order, the failed frame names its file, and each "success" is the success
// rule applied to the errors it sits beside.
TEST(BatchRun, TheResultsDoNotDependOnTheThreadsAndFailedFramesAreRecorded) {
  Dir d;
  for (int i = 0; i < 6; ++i) {
    SimOptions o = dataset_frame_options(SimOptions{}, i);
    write_frame_directory(simulate_frame(o, "<test>"), (d.path / "set" / ("f" + std::to_string(i))).string());
  }
  d.write("set/f2/color.png", "not a png");
  const auto frames = list_dataset((d.path / "set").string());
  BatchOptions o;
  o.match.init = MatchInit::perturb;
  std::string first;
  for (const int threads : {2, 1}) {
    const fs::path out = d.path / ("out" + std::to_string(threads));
    fs::create_directories(out);
    {
      Journal journal((out / "journal.jsonl").string(), o.header());
      const BatchProgress p = run_batch(frames, pending_frames(frames, journal), o, nullptr, journal, threads);
      EXPECT_EQ(p.done, 6u);
      EXPECT_EQ(p.failed, 1u);
    }
    const ResultsSummary s = write_results(frames, (out / "journal.jsonl").string(), BatchTask::match, out.string());
    EXPECT_EQ(s.frames, 6u);
    EXPECT_EQ(s.failed, 1u);
    EXPECT_EQ(s.missing, 0u);
    const std::string results = slurp(out / "results.jsonl");
    if (first.empty()) first = results;
    else EXPECT_EQ(results, first);
  }
  std::istringstream lines(first);
  std::string line;
  for (std::size_t i = 0; std::getline(lines, line); ++i) {
    const json r = json::parse(line);
    EXPECT_EQ(r["frame"].get<std::size_t>(), i);
    if (i == 2) {
      EXPECT_EQ(r["status"], "failed");
      EXPECT_NE(r["error"].get<std::string>().find("f2/color.png"), std::string::npos) << r["error"];
      continue;
    }
    ASSERT_EQ(r["status"], "ok") << r.dump();
    const json& f = r["fits"][0];
    const json& e = f["errors"];
    const bool rule = e["position_m"].get<double>() <= 0.25 && e["heading_deg"].get<double>() <= 2 && e["tilt_deg"].get<double>() <= 1 &&
                      e["flir_px"].get<double>() <= 1 && e["ladar_px"].get<double>() <= 0.5;
    EXPECT_EQ(f["success"].get<bool>(), rule);
    EXPECT_TRUE(r["meta"].contains("range_m"));
  }
}

TEST(Report, Base64AsRfc4648) {
  const auto b = [](const std::string& s) { return base64(std::vector<unsigned char>(s.begin(), s.end())); };
  EXPECT_EQ(b(""), "");
  EXPECT_EQ(b("f"), "Zg==");
  EXPECT_EQ(b("fo"), "Zm8=");
  EXPECT_EQ(b("foo"), "Zm9v");
  EXPECT_EQ(b("foobar"), "Zm9vYmFy");
}

}  // namespace
}  // namespace mv::batch
