// ripples: the command line. Exit codes: 0 success, 2 bad configuration or command line,
// 3 a run that failed (an unwritable output folder, a bed that would not settle, a bad bed file,
// a missing or damaged checkpoint, a numerical fault), 130 / 143 a run stopped by SIGINT / SIGTERM
// after writing a final checkpoint (128 + the signal's number, as a shell reports a killed job):
// `ripples resume DIR` continues it.
#include <CLI/CLI.hpp>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <exception>
#include <fmt/format.h>
#include <optional>

#include "ripples/config/config.hpp"
#include "ripples/io/run_output.hpp"
#include "ripples/sim/run.hpp"
#include "ripples/version.hpp"

using namespace ripples;

namespace {

Config load(const std::string& file) { return file.empty() ? Config{} : load_config_file(file); }

}  // namespace

int main(int argc, char** argv) {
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

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }

  try {
    if (*config) {
      std::fputs(to_toml(load(config_file)).c_str(), stdout);
      if (std::fflush(stdout) != 0 || std::ferror(stdout)) {
        fmt::print(stderr, "ripples: error: cannot write the configuration to stdout: {}\n", std::strerror(errno));
        return 3;
      }
      return 0;
    }
    if (*bed) {
      const std::size_t n = make_bed(load(bed_cfg_file), bed_out);
      fmt::print("wrote {} ({} grains)\n", bed_out, n);
      return 0;
    }
    RunResult r;
    if (*resume) {
      r = resume_case(resume_dir, resume_duration);
    } else {
      Config cfg = load(run_file);
      if (!run_dir.empty()) cfg.output.dir = run_dir;
      if (run_duration) cfg.time.duration = *run_duration;
      validate(cfg);
      r = run_case(cfg);
    }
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
    fmt::print(stderr, "ripples: configuration error: {}\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    fmt::print(stderr, "ripples: error: {}\n", e.what());
    return 3;
  }
}
