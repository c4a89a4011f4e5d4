// `modelview batch`: a task (match or recognize) over every frame of a data set, on
// every core and, with --mpi under mpirun, across machines; a journal that makes a
// killed run resumable; the results in the data set's order; and a report
// (docs/batch.md).
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>

#include "apps/batch/batch_runner.h"
#include "apps/batch/mpi_batch.h"
#include "apps/batch/report.h"
#include "apps/batch/results.h"
#include "apps/cli_checks.h"
#include "apps/commands.h"
#include "apps/match_options_file.h"
#include "geometry/error.h"
#include "geometry/file_io.h"

namespace mv::app {
namespace {

namespace fs = std::filesystem;
using namespace mv::batch;

struct BatchArgs {
  std::string dataset, out, task = "match", options_file, init, models, progress = "auto";
  std::vector<std::string> assignments;
  std::uint64_t seed = 1;
  int threads = 0, top = RecognizeOptions{}.top_k, coregister = FrameRecognitionOptions{}.coregister;
  bool mpi = false, no_report = false;
  CLI::Option* seed_flag = nullptr;
};

BatchOptions batch_options(const BatchArgs& a) {
  BatchOptions o;
  if (a.task == "match") o.task = BatchTask::match;
  else if (a.task == "recognize") o.task = BatchTask::recognize;
  else throw InputError("<command line>", "--task", "expected match or recognize; got '" + a.task + "'");
  if (!a.options_file.empty()) apply_match_options_file(o.match, a.options_file);
  apply_match_option_assignments(o.match, a.assignments);
  if (!a.init.empty()) {
    const auto init = match_init_from_string(a.init);
    if (!init) throw InputError("<command line>", "--init", "expected truth, perturb, pose, headings or detect; got '" + a.init + "'");
    o.match.init = *init;
  }
  if (a.seed_flag->count() > 0) o.match.seed = a.seed;
  o.models = a.models;
  o.recognize.top_k = a.top;
  o.recognize.coregister = a.coregister;
  if (o.task == BatchTask::match && !a.models.empty()) throw InputError("<command line>", "--models", "is for --task recognize");
  o.validate();
  return o;
}

// Progress on a terminal: one line redrawn (frames, rate, ETA, failures); otherwise a
// plain line every 10 s and at the end.
class ProgressPrinter {
 public:
  ProgressPrinter(std::string mode, std::size_t total) : total_(total) {
    bar_ = mode == "bar" || (mode == "auto" && ::isatty(STDERR_FILENO));
    quiet_ = mode == "none";
  }
  void operator()(const BatchProgress& p) {
    if (quiet_) return;
    const double rate = p.seconds > 0 ? p.done / p.seconds : 0;
    const double eta = rate > 0 ? (p.pending - p.done) / rate : 0;
    std::ostringstream s;
    s << (p.skipped + p.done) << "/" << total_ << " frames, " << std::fixed << std::setprecision(2) << rate << " frames/s, ETA "
      << std::setprecision(0) << eta << " s, " << p.failed << " failed";
    if (bar_) {
      const double f = total_ ? double(p.skipped + p.done) / total_ : 1;
      const int n = static_cast<int>(f * 30);
      std::cerr << "\r[" << std::string(n, '#') << std::string(30 - n, '.') << "] " << s.str() << "   " << std::flush;
      if (p.done == p.pending) std::cerr << "\n";
    } else if (p.done == p.pending || p.seconds - last_ >= 10) {
      std::cerr << "batch: " << s.str() << "\n";
      last_ = p.seconds;
    }
  }

 private:
  std::size_t total_;
  bool bar_ = false, quiet_ = false;
  double last_ = 0;
};

// This process's peak resident memory, MiB (VmHWM; 0 where /proc does not say).
double peak_resident_mib() {
  std::ifstream in("/proc/self/status");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("VmHWM:", 0) == 0) return std::stod(line.substr(6)) / 1024;
  return 0;
}

// The result folder may not be the data set's own folder nor a frame folder, and none of
// the files batch writes there may be an input: the list file or a frame's scene.
void check_results_folder(const std::string& out, const std::string& dataset, const std::vector<DatasetFrame>& frames) {
  std::error_code ec;
  const fs::path o = fs::weakly_canonical(out, ec), d = fs::weakly_canonical(dataset, ec);
  if (o == d) throw InputError("<command line>", "--out", "is the data set itself; name a results folder of its own");
  if (fs::exists(o / "scene.yaml", ec)) throw InputError("<command line>", "--out", "is a frame folder (it holds scene.yaml)");
  if (fs::exists(o, ec) && !fs::is_directory(o, ec)) throw InputError(out, "--out", "exists and is not a folder");
  std::vector<std::string> inputs = {dataset};
  for (const DatasetFrame& f : frames) inputs.push_back(f.scene);
  for (const char* name : {"journal.jsonl", "timings.jsonl", "results.jsonl", "results.csv", "timings.csv", "report.html"})
    require_output_distinct((fs::path(out) / name).string(), inputs, "--out");
}

// Rank 0, or the only process: the journal, the frames, the result files, the report.
int run_coordinator(const BatchArgs& a, const BatchOptions& options, const std::vector<DatasetFrame>& frames, MpiSession& mpi,
                    const BatchLibrary* lib) {
  fs::create_directories(a.out);
  const std::string journal_path = (fs::path(a.out) / "journal.jsonl").string();
  Journal journal(journal_path, options.header());
  Journal timings((fs::path(a.out) / "timings.jsonl").string(), nlohmann::json{{"modelview_batch_timings", 1}});
  const std::vector<std::size_t> pending = pending_frames(frames, journal);
  std::cout << "batch: " << to_string(options.task) << " over " << frames.size() << " frames of " << a.dataset << " (" << frames.size() - pending.size()
            << " done before), " << (mpi.size() > 1 ? std::to_string(mpi.size()) + " MPI ranks" : std::string("one process")) << "\n";
  ProgressPrinter printer(a.progress, frames.size());
  const TimingSink timing = [&](const FrameTiming& t) { timings.append({{"id", t.id}, {"seconds", t.seconds}, {"rank", t.rank}}); };
  const BatchProgress p = mpi.size() > 1 ? run_batch_coordinator(mpi, frames, pending, options, lib, journal, a.threads, printer, timing)
                                         : run_batch(frames, pending, options, lib, journal, a.threads, printer, timing);
  const ResultsSummary s = write_results(frames, journal_path, options.task, a.out);
  std::cout << std::fixed << std::setprecision(2) << "ran " << p.done << " frames in " << p.seconds << " s ("
            << (p.seconds > 0 ? p.done / p.seconds : 0) << " frames/s), " << p.failed << " failed; journal " << std::setprecision(2)
            << (p.done ? 1e3 * p.journal_seconds / p.done : 0) << " ms/frame";
  if (mpi.size() > 1) std::cout << ", hand-out " << (p.done ? 1e6 * p.handout_seconds / p.done : 0) << " us/frame on rank 0";
  std::cout << ", peak memory " << std::setprecision(0) << peak_resident_mib() << " MiB; results: " << s.frames << " frames ("
            << s.failed << " failed) in " << (fs::path(a.out) / "results.csv").string() << " and results.jsonl\n";
  if (!a.no_report) {
    const std::string report = write_report(frames, a.out, options);
    std::cout << "report: " << report << "\n";
  }
  return 0;
}


int run(const BatchArgs& a) {
  if (a.dataset.empty()) throw InputError("<command line>", "dataset", "is required");
  if (a.out.empty()) throw InputError("<command line>", "--out", "is required (a results folder)");
  const BatchOptions options = batch_options(a);
  const std::vector<DatasetFrame> frames = list_dataset(a.dataset);
  check_results_folder(a.out, a.dataset, frames);
  MpiSession mpi(a.mpi);
  try {
    BatchLibrary library;
    if (options.task == BatchTask::recognize) {
      library.entries = model_library_entries(options.models);
      library.models = load_library_models(library.entries, options.models);
    }
    const BatchLibrary* lib = options.task == BatchTask::recognize ? &library : nullptr;
    if (!mpi.coordinator()) {  // an MPI worker: frames from rank 0, records back to it
      run_batch_worker(mpi, frames, options, lib, a.threads);
      return 0;
    }
    return run_coordinator(a, options, frames, mpi, lib);
  } catch (const std::exception& e) {
    mpi.abort_with_error(e.what());  // with other ranks: says why, and ends them all (status 2)
    throw;
  }
}

}  // namespace

Command add_batch_command(CLI::App& modelview) {
  auto a = std::make_shared<BatchArgs>();
  CLI::App* c = modelview.add_subcommand("batch", "Run match or recognize over every frame of a data set, resumably, with a report");
  c->add_option("dataset", a->dataset, "a folder of frame folders or scene files, or a list file (one per line)");
  c->add_option("--out", a->out, "results folder: journal.jsonl, results.csv, results.jsonl, timings.jsonl, report.html");
  c->add_option("--task", a->task, "match or recognize")->capture_default_str();
  c->add_option("--options", a->options_file, "match options file (YAML; `modelview match --print-options` writes a complete one)");
  c->add_option("--set", a->assignments, "match option key=value (after --options), e.g. restarts.count=2");
  c->add_option("--init", a->init, "match start: pose, truth, perturb, headings or detect (default: the options')");
  a->seed_flag = c->add_option("--seed", a->seed, "seed of the perturbed start; frame i uses seed + i")->check(whole_number_check());
  c->add_option("--models", a->models, "recognize: the library (a folder, a .yaml library, or a list: a.obj,builtin:apc)");
  c->add_option("--top", a->top, "recognize: hypotheses kept per candidate")->capture_default_str()->check(CLI::Range(1, 1000));
  c->add_option("--coregister", a->coregister, "recognize on the paper's rig: hypotheses coregistered per candidate (0: range only)")
      ->capture_default_str()
      ->check(CLI::Range(0, 100));
  c->add_option("--threads", a->threads, "frames at once (0: all cores)")->capture_default_str()->check(CLI::Range(0, 1024));
  c->add_flag("--mpi", a->mpi, "hand the frames out across MPI ranks from rank 0 (run as mpirun -np N modelview batch ... --mpi)");
  c->add_option("--progress", a->progress, "auto (a bar on a terminal, else lines), bar, lines or none")
      ->capture_default_str()
      ->check(CLI::IsMember({"auto", "bar", "lines", "none"}));
  c->add_flag("--no-report", a->no_report, "do not write report.html");
  return {c, [a] { return run(*a); }};
}

}  // namespace mv::app
