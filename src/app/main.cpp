// ripples: the command line. Exit codes: 0 success, 2 bad configuration or command line,
// 3 a run that failed (an unwritable output folder, a bed that would not settle, a bad bed file,
// a missing or damaged checkpoint, a numerical fault), 130 / 143 a run stopped by SIGINT / SIGTERM
// after writing a final checkpoint (128 + the signal's number, as a shell reports a killed job):
// `ripples resume DIR` continues it.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <exception>
#include <fmt/format.h>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <optional>

#include "ripples/config/config.hpp"
#include "ripples/io/run_output.hpp"
#include "ripples/parallel/mpi_session.hpp"
#include "ripples/studies/dispersion_study.hpp"
#include "ripples/run/run.hpp"
#include "ripples/studies/sweep.hpp"
#include "ripples/studies/threshold_study.hpp"
#include "ripples/version.hpp"

using namespace ripples;

namespace {

Config load(const std::string& file) { return file.empty() ? Config{} : load_config_file(file); }

std::string self_executable(const char* argv0) {
  std::error_code ec;
  const auto p = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::string(argv0) : p.string();
}

// The options that make a study command one step of itself or its Slurm jobs (docs/cluster.md),
// the same on `sweep`, `threshold` and `dispersion`.
struct StudyCli {
  bool slurm = false, gather = false;
  std::optional<std::size_t> point;
  SlurmOptions options;
};

// The --slurm options, which the jobs' command lines leave out; all but --slurm take a value.
const std::vector<std::string> kSlurmValueOptions = {"--slurm-time", "--slurm-gather-time", "--slurm-partition",
                                                     "--slurm-account", "--slurm-cpus", "--sbatch"};

void add_study_options(CLI::App* cmd, StudyCli& s) {
  auto* slurm = cmd->add_flag("--slurm", s.slurm,
                              "run nothing: write DIR/slurm/, a Slurm job array of the points, a gather job after it "
                              "and submit.sh (docs/cluster.md)");
  auto* point = cmd->add_option("--point", s.point, "run point K (0, 1, ...) alone, no summary: an array task's step");
  auto* gather = cmd->add_flag("--gather", s.gather,
                               "run nothing: the summary (and fit) of the finished runs of DIR, as at the end of a run");
  slurm->excludes(point)->excludes(gather);
  point->excludes(gather);
  const std::string group = "Slurm (with --slurm)";
  cmd->add_option("--slurm-time", s.options.time, "time limit of each array task (sbatch --time, e.g. 12:00:00)")
      ->needs(slurm)->group(group);
  cmd->add_option("--slurm-gather-time", s.options.gather_time, "time limit of the gather job")
      ->capture_default_str()->needs(slurm)->group(group);
  cmd->add_option("--slurm-partition", s.options.partition, "sbatch --partition")->needs(slurm)->group(group);
  cmd->add_option("--slurm-account", s.options.account, "sbatch --account")->needs(slurm)->group(group);
  cmd->add_option("--slurm-cpus", s.options.cpus, "cores of each task (sbatch --cpus-per-task; its OMP_NUM_THREADS)")
      ->capture_default_str()->needs(slurm)->group(group);
  cmd->add_option("--sbatch", s.options.extra, "another sbatch option for every job, e.g. --sbatch=--qos=long")
      ->allow_extra_args(false)->needs(slurm)->group(group);
}

// The step the options ask for. With --slurm, the command line the jobs run: this one, by the
// absolute path of this executable, without the --slurm options, run from the current folder.
StudyStep study_step(const StudyCli& s, int argc, char** argv, const std::string& executable) {
  StudyStep step;
  if (s.point) step = {StudyStep::Kind::point, *s.point, {}, {}, {}};
  if (s.gather) step.kind = StudyStep::Kind::gather;
  if (!s.slurm) return step;
  step.kind = StudyStep::Kind::slurm;
  step.slurm = s.options;
  step.command = {executable};
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const auto is = [&](const std::string& o) { return a == o || a.rfind(o + "=", 0) == 0; };
    if (a == "--slurm") continue;
    const auto o = std::find_if(kSlurmValueOptions.begin(), kSlurmValueOptions.end(), is);
    if (o == kSlurmValueOptions.end()) {
      step.command.push_back(a);
    } else if (a == *o) {
      ++i;  // its value, the next word
    }
  }
  step.workdir = std::filesystem::current_path().string();
  return step;
}

}  // namespace

int main(int argc, char** argv) {
  // Under mpirun with several ranks `ripples run` and `ripples resume` decompose the box into
  // slabs, one a rank (docs/cluster.md).
  MpiSession mpi(argc, argv);
  CLI::App app{"ripples: discrete-element simulation of wind-blown sand (Duran, Claudin & Andreotti 2014)"};
  app.set_version_flag("--version", fmt::format("ripples {} ({})", version, git_hash));
  app.require_subcommand(1);

  std::string run_file, run_dir, config_file, bed_cfg_file, bed_out;
  std::optional<double> run_duration;
  auto* run = app.add_subcommand("run", "run a case (the built-in default case without a file)");
  run->add_option("case", run_file, "case file (TOML)");
  run->add_option("-o,--output", run_dir, "output folder (overrides output.dir)");
  run->add_option("--duration", run_duration, "simulated time [sqrt(d/g)] (overrides time.duration)");

  std::string resume_dir;
  std::optional<double> resume_duration;
  auto* resume = app.add_subcommand("resume", "continue a run from DIR/checkpoint.h5 (docs/restart.md)");
  resume->add_option("dir", resume_dir, "the run's output folder")->required();
  resume->add_option("--duration", resume_duration,
                     "new time.duration [sqrt(d/g)]: the total simulated time from the start of the run, to extend it");

  auto* config = app.add_subcommand("config", "print the full effective configuration as TOML");
  config->add_option("case", config_file, "case file (TOML); the default case without one");

  auto* bed = app.add_subcommand("bed", "build the bed of a case and save it (for bed.source = \"file\")");
  bed->add_option("case", bed_cfg_file, "case file (TOML)");
  bed->add_option("-o,--output", bed_out, "bed file to write (HDF5)")->required();

  std::string sweep_file, sweep_dir;
  std::size_t sweep_jobs = 0;
  auto* sweep = app.add_subcommand("sweep", "run a sweep of cases in parallel (resumable), with a summary table");
  sweep->add_option("file", sweep_file, "sweep file (TOML: case, set, grid, run; docs/transport.md)")->required();
  sweep->add_option("-o,--output", sweep_dir, "output folder of the sweep")->required();
  sweep->add_option("-j,--jobs", sweep_jobs, "runs at once (default: the sweep file's jobs, else the cores)");
  StudyCli sweep_step;
  add_study_options(sweep, sweep_step);

  std::string th_case, th_dir;
  std::vector<double> th_u;
  std::optional<double> th_duration;
  std::size_t th_jobs = 0;
  std::string dis_case, dis_dir;
  std::vector<int> dis_modes;
  double dis_amp = 2;
  std::optional<double> dis_duration;
  std::size_t dis_jobs = 0;
  auto* dispersion = app.add_subcommand("dispersion", "growth rates of sine beds of several modes, fit of sigma(k)");
  dispersion->add_option("case", dis_case, "case file (TOML); the built-in case without one");
  dispersion->add_option("-o,--output", dis_dir, "output folder (runs, summary, dispersion.toml)")->required();
  dispersion->add_option("--modes", dis_modes, "mode numbers m (k = 2 pi m / L), e.g. --modes 2 3 4 6")->required();
  dispersion->add_option("--amplitude", dis_amp, "amplitude of the sine beds [d]")->capture_default_str();
  dispersion->add_option("--duration", dis_duration, "simulated time of each run [sqrt(d/g)]");
  dispersion->add_option("-j,--jobs", dis_jobs, "runs at once (default: the cores)");
  std::string dis_flat;
  std::vector<std::uint64_t> dis_seeds;
  dispersion->add_option("--seeds", dis_seeds,
                         "bed.seed values: every mode on as many beds, sigma their mean with their scatter (default: "
                         "the case's one bed)");
  dispersion->add_option("--flat-bed", dis_flat,
                         "a run from a flat bed at the same wind (its folder): compare the wavelength that emerged in it "
                         "with the most unstable one")
      ->check(CLI::ExistingDirectory);
  std::vector<std::string> dis_with;
  dispersion->add_option("--with", dis_with,
                         "other `ripples dispersion` folders at the same wind (another box, other beds): their finished "
                         "runs join this sweep's in the fit (then fewer than three --modes will do)")
      ->check(CLI::ExistingDirectory);
  bool dis_fit_only = false;
  dispersion->add_flag("--fit-only", dis_fit_only,
                       "run nothing: fit the runs of DIR already finished (the same --modes and --seeds as the sweep)");
  StudyCli dis_step;
  add_study_options(dispersion, dis_step);
  dispersion->get_option("--fit-only")->excludes("--slurm")->excludes("--point")->excludes("--gather");

  auto* threshold = app.add_subcommand("threshold", "measure u_th: runs at several u_*, fit of q_s(u_*)");
  threshold->add_option("case", th_case, "case file (TOML); the built-in case without one");
  threshold->add_option("-o,--output", th_dir, "output folder (runs, summary, threshold.toml)")->required();
  threshold->add_option("--u-star", th_u, "shear velocities [sqrt(g d)], e.g. --u-star 3 4 5 6")->required();
  threshold->add_option("--duration", th_duration, "simulated time of each run [sqrt(d/g)]");
  threshold->add_option("-j,--jobs", th_jobs, "runs at once (default: the cores)");
  std::optional<double> th_spin;
  double th_spin_time = 40;
  threshold->add_option("--spin-up", th_spin,
                        "first blow the bed at this u_* [sqrt(g d)] and start every run from its final state, in "
                        "transport (needed below the static threshold)");
  threshold->add_option("--spin-up-duration", th_spin_time, "simulated time of the spin-up run [sqrt(d/g)]")->capture_default_str();
  StudyCli th_step;
  add_study_options(threshold, th_step);
  bool th_spin_only = false;
  threshold->add_flag("--spin-up-only", th_spin_only, "run the spin-up run alone (the first job of --slurm)")
      ->needs("--spin-up")->excludes("--slurm")->excludes("--point")->excludes("--gather");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }

  const int ranks = world_size();
  const bool first_rank = world_rank() == 0;
  if (ranks > 1 && !*run && !*resume) {
    // The studies start runs of their own (as processes, or as Slurm tasks); the other commands
    // are quick and serial.
    if (first_rank)
      fmt::print(stderr,
                 "ripples: started on {} MPI ranks: only `ripples run` and `ripples resume` run on several ranks. "
                 "Start the other commands without mpirun (a study's runs on a cluster: --slurm, docs/cluster.md)\n",
                 ranks);
    return 2;
  }
  // Several ranks: an error on one rank (a file rank 0 cannot write, a fault in one slab) stops
  // every rank, since the others would wait for it in their next collective.
  auto failed = [&](const char* what, const char* message, int code) {
    if (ranks == 1) {
      fmt::print(stderr, "ripples: {}{}\n", what, message);
      return code;
    }
    fmt::print(stderr, "ripples: {}(rank {} of {}) {}\n", what, world_rank(), ranks, message);
    std::fflush(stderr);
    abort_all(code);
  };

  try {
    if (*config) {
      std::fputs(to_toml(load(config_file)).c_str(), stdout);
      if (std::fflush(stdout) != 0 || std::ferror(stdout)) {
        fmt::print(stderr, "ripples: error: cannot write the configuration to stdout: {}\n", std::strerror(errno));
        return 3;
      }
      return 0;
    }
    const std::string exe = self_executable(argv[0]);
    if (*sweep) {
      SweepPlan plan = load_sweep(sweep_file, sweep_dir);
      if (sweep_jobs > 0) plan.jobs = sweep_jobs;
      return run_study_step(plan, study_step(sweep_step, argc, argv, exe), "sweep", exe).code;
    }
    if (*dispersion)
      return run_dispersion(dis_case, dis_dir, dis_modes, dis_amp, dis_duration, dis_jobs, dis_flat, dis_seeds, dis_with,
                            dis_fit_only, exe, study_step(dis_step, argc, argv, exe));
    if (*threshold) {
      StudyStep step = study_step(th_step, argc, argv, exe);
      if (th_spin_only) step.kind = StudyStep::Kind::spin_up;
      return run_threshold(th_case, th_dir, th_u, th_duration, th_jobs, th_spin, th_spin_time, exe, step);
    }
    if (*bed) {
      const std::size_t n = make_bed(load(bed_cfg_file), bed_out);
      fmt::print("wrote {} ({} grains)\n", bed_out, n);
      return 0;
    }
    RunResult r;
    RunHooks hooks;
    hooks.several_ranks = true;  // (under mpirun -np N: the run decomposed over the ranks)
    if (*resume) {
      r = resume_case(resume_dir, resume_duration, hooks);
    } else {
      Config cfg = load(run_file);
      if (!run_dir.empty()) cfg.output.dir = run_dir;
      if (run_duration) cfg.time.duration = *run_duration;
      validate(cfg);
      r = run_case(cfg, hooks);
    }
    if (!first_rank) return r.stopped_by_signal ? 128 + r.stopped_by_signal : 0;
    if (r.stopped_by_signal) {
      fmt::print("stopped at t = {:.3f} sqrt(d/g) (step {}) by signal {}; checkpoint in {}/checkpoint.h5: continue with "
                 "`ripples resume {}`\n", r.sim_time, r.steps, r.stopped_by_signal, r.dir, r.dir);
      return 128 + r.stopped_by_signal;
    }
    fmt::print("done: {} steps to t = {:.3f} sqrt(d/g) in {:.1f} s\nresults in {}/: run.h5 (time series, snapshots), "
               "run.xdmf (open in ParaView), bed.h5 (initial bed), config.toml (effective configuration), checkpoint.h5 "
               "(the state at the end: `ripples resume {}/ --duration T` extends the run)\n",
               r.steps, r.sim_time, r.wall_seconds, r.dir, r.dir);
    return 0;
  } catch (const ConfigError& e) {
    return failed("configuration error: ", e.what(), 2);
  } catch (const std::exception& e) {
    return failed("error: ", e.what(), 3);
  }
}
