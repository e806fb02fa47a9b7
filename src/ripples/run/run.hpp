// The driver of `ripples run`, `ripples resume` and `ripples bed`: sets up the grains, steps the
// simulation, schedules the analyzers (time series, snapshots, tracks, progress lines, wind
// profiles), checks for numerical faults and writes checkpoints (docs/restart.md).
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "ripples/analysis/bed_profile.hpp"
#include "ripples/config/config.hpp"
#include "ripples/core/grains.hpp"

namespace ripples {

class Simulation;

struct RunResult {
  std::string dir, run_file, bed_file;
  std::uint64_t steps = 0;
  real sim_time = 0, wall_seconds = 0;
  // SIGINT or SIGTERM stopped the run at the end of a step, after a final checkpoint (the CLI
  // exits with 128 + the signal's number); 0: it ran to its end.
  int stopped_by_signal = 0;
  std::size_t checkpoints = 0;     // written by this process
  real checkpoint_seconds = 0;     // wall time spent writing them (run.h5 sync included)
  real max_overlap = 0;            // largest overlap after any step of this process [d]
};

// For tests: called after every step, before the fault checks (inject a fault, raise a signal).
struct RunHooks {
  std::function<void(Simulation&)> after_step;
  // false: no progress lines (settling and run) on stderr; a caller that shows progress its own
  // way (the Python interface's callback) turns them off.
  bool progress_lines = true;
  // Called every 0.1 sqrt(d/g) while a poured bed settles, before the run's first step (the
  // Python interface checks for Ctrl-C there; what it throws stops the run).
  std::function<void()> while_settling;
  // true: under mpirun with several ranks, decompose the run over them (the command line).
  // false: the caller runs on one rank, and a process started on several is refused.
  bool several_ranks = false;
};

// Builds (or loads) the bed, saves it as <dir>/bed.h5 with the effective configuration as
// <dir>/config.toml, runs for cfg.time.duration and writes <dir>/run.h5 (+ run.xdmf) and
// checkpoints <dir>/checkpoint.h5. Throws NumericalFault (run/faults.hpp) on a numerical fault,
// leaving the last checkpoint as it was.
RunResult run_case(const Config& cfg, const RunHooks& hooks = {});

// Continues the run in dir from dir/checkpoint.h5 with dir/config.toml, appending to dir/run.h5
// (cut back to the checkpoint first). duration: a new time.duration (the total simulated time from
// the start of the run, not from the checkpoint); it is written to dir/config.toml and run.h5.
// The continuation is bit for bit the uninterrupted run at the same thread count. Throws
// ConfigError if dir/config.toml differs from the configuration of the checkpoint (other than in
// time.duration) or duration is before the checkpoint, IoError for a missing or damaged file.
RunResult resume_case(const std::string& dir, std::optional<real> duration, const RunHooks& hooks = {});

// Whether `ripples resume DIR` (DIR = cfg.output.dir) would continue DIR's checkpoint as the run
// of cfg, for a study that starts an interrupted point again (studies/sweep): the checks
// resume_case makes before it builds anything (the checkpoint sealed and readable, DIR/config.toml
// its configuration, time.duration not before it), cfg that same configuration, time.duration
// included (output.dir aside: it names the folder however it is spelt), and DIR/run.h5 an HDF5 file.
struct ResumeCheck {
  bool found = false;   // DIR/checkpoint.h5 exists
  bool usable = false;  // and it can be resumed: from `time` (step `step`)
  real time = 0;
  std::uint64_t step = 0;
  std::string why;      // found but not usable: the reason
};
ResumeCheck check_resume(const Config& cfg);

// A run stepped by its caller (the Python interface's Run): started (the bed built, its first
// analysis and checkpoint written) or resumed, advanced step by step, finished. run_case and
// resume_case are start or resume, advance to last_step() and finish: the same steps, the same files.
class RunSession {
 public:
  static std::unique_ptr<RunSession> start(const Config& cfg, const RunHooks& hooks = {});
  static std::unique_ptr<RunSession> resume(const std::string& dir, std::optional<real> duration,
                                            const RunHooks& hooks = {});
  ~RunSession();
  RunSession(const RunSession&) = delete;
  RunSession& operator=(const RunSession&) = delete;

  // Steps until step `step` (at most last_step()) or until SIGINT or SIGTERM; returns the signal
  // that stopped it (0: none). Throws NumericalFault as run_case does.
  int advance(std::uint64_t step);
  // The final checkpoint and, if the run reached last_step(), the end-of-run output (summaries,
  // final_bed.h5); before it, the run can be resumed from its checkpoint. Once only.
  RunResult finish();
  bool finished() const;
  std::uint64_t last_step() const;  // the step of time.duration
  const Simulation& simulation() const;
  const Config& config() const;
  real phi_b() const;  // the bed volume fraction of Z(x) and q_s (1 without the wind)

 private:
  struct Impl;
  explicit RunSession(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// phi_b (for Z(x) and q_s) and the bed surface of the initial grains: measured, phi_b replaced by
// wind.bed_volume_fraction if given; {1, 0} without wind or bed following. Throws ConfigError for
// a bed with no bulk to measure.
BedMeasure initial_bed_measure(const Config& cfg, const Grains& g);

// Builds the bed of cfg and saves it to path; returns the number of grains.
std::size_t make_bed(const Config& cfg, const std::string& path);

}  // namespace ripples
