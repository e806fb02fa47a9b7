// Sweeps: many independent runs of one case with parameters changed, run in parallel as separate
// processes, resumable, with a summary table of what each run measured (docs/transport.md "Sweeps").
//
// A sweep file (TOML):
//   case = "base.toml"          # optional: the case the runs start from (default: built-in case)
//   jobs = 2                    # optional: runs at once (default: the number of cores)
//   [set]                       # optional: keys set in every run
//   "time.duration" = 300
//   [grid]                      # every combination of these lists (row-major, first key slowest)
//   "wind.u_star" = [4, 5, 6]
//   "bed.seed" = [1, 2]
//   [[run]]                     # and/or explicit runs, each a table of keys
//   "wind.u_star" = 7
// Keys are the dotted keys of docs/config.md, quoted or as nested tables.
#pragma once

#include <cstddef>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "ripples/config/config.hpp"
#include "ripples/run/transport_output.hpp"
#include "ripples/studies/slurm.hpp"

namespace ripples {

struct SweepRun {
  std::string name;  // folder name under the sweep's output folder
  std::vector<std::pair<std::string, std::string>> values;  // swept key -> value as TOML text
  Config config;     // the effective configuration (output.dir set to the run's folder)
};

struct SweepPlan {
  std::string dir;                  // output folder of the sweep
  std::vector<std::string> keys;    // the swept keys, in table order
  std::vector<SweepRun> runs;
  std::size_t jobs = 0;             // 0: the number of cores
};

// Reads a sweep file; every run's configuration is built and validated before anything runs, so a
// bad value stops the sweep at once (ConfigError naming the run and the key).
SweepPlan load_sweep(const std::string& path, const std::string& out_dir);
// The same from a base case and a list of runs given as key -> TOML value text.
SweepPlan make_sweep(const std::string& base_case_text, const std::string& origin, const std::string& base_dir,
                     const std::vector<std::pair<std::string, std::string>>& fixed,
                     const std::vector<std::pair<std::string, std::vector<std::string>>>& grid,
                     const std::string& out_dir);

struct SweepOutcome {
  std::size_t ran = 0, skipped = 0, failed = 0;
  std::vector<std::string> failures;  // "name: exit code n, see name/log.txt"
  std::map<std::string, real> resumed_from;  // the runs continued from a checkpoint: its time
};

// Runs the runs not finished yet (a finished run has DIR/<name>/summary.toml), `jobs` at once,
// each as `<executable> run <name>/case.toml -o <name>` with its output in <name>/log.txt and
// OMP_NUM_THREADS = max(1, cores / jobs). Then writes DIR/summary.csv and DIR/summary.h5.
// An interrupted run whose folder holds a checkpoint that `ripples resume` would continue as this
// run (check_resume: the same configuration) is run as `<executable> resume <name>` instead, its
// log appended to: the result is the uninterrupted run's bit for bit. A checkpoint that cannot be
// resumed (damaged, of another case) is named in the log and the run starts over.
SweepOutcome run_sweep(const SweepPlan& plan, const std::string& executable);
// Run `index` of the plan alone, as run_sweep runs it (an array task of --slurm): skipped when
// finished, else run in the foreground with OMP_NUM_THREADS as this process has it (else its
// cores). No summary: the gather step writes it. ConfigError if there is no such run.
SweepOutcome run_sweep_point(const SweepPlan& plan, std::size_t index, const std::string& executable);

// One row per run: the swept values and the run's summary.toml (missing: not finished).
struct SweepRow {
  const SweepRun* run = nullptr;
  bool finished = false;
  TransportSummary summary;
};
std::vector<SweepRow> read_sweep_results(const SweepPlan& plan);
void write_sweep_summary(const SweepPlan& plan, const std::vector<SweepRow>& rows);

// Reads a summary.toml written by TransportRecorder::finish.
TransportSummary read_summary_toml(const std::string& path);

// Prints what a sweep did (runs, failures); returns 3 when a run failed (the others are kept and
// summarised), else 0: the exit code of the sweep commands.
int report_sweep(const SweepOutcome& o, const std::string& dir);

// What a study command does with its plan (docs/cluster.md): every run here (all, the default);
// one of them (point: an array task, `--point K`); only the end, the summary of the finished runs
// and the caller's fit (gather: `--gather`); or the Slurm scripts that do these (slurm: `--slurm`).
// spin_up: `ripples threshold --spin-up-only`, its spin-up run alone.
struct StudyStep {
  enum class Kind { all, point, gather, slurm, spin_up };
  Kind kind = Kind::all;
  std::size_t point = 0;
  SlurmOptions slurm;
  std::vector<std::string> command;  // (slurm) the command line as given, without the --slurm options
  std::string workdir;               // (slurm) where it was given
};

// The step's part of the plan: all: run_sweep and report_sweep; point: run_sweep_point; gather: the
// summary of the finished runs (exit code 3 if some are not); slurm: write_slurm_scripts (name: the
// command; spin_up: a spin-up job first). fit: whether the caller's fit follows (all, gather).
struct StepResult {
  int code = 0;
  bool fit = false;
};
StepResult run_study_step(const SweepPlan& plan, const StudyStep& step, const std::string& name,
                          const std::string& executable, bool spin_up = false);

// The text of a case file ("" for the built-in case), its name for messages (origin) and the
// folder its relative paths are resolved against (base_dir).
std::string read_case(const std::string& case_file, std::string& origin, std::string& base_dir);

}  // namespace ripples
