#include "ripples/studies/slurm.hpp"

#include <sys/stat.h>

#include <cctype>
#include <filesystem>
#include <fstream>
#include <regex>

#include <fmt/format.h>

#include "ripples/config/toml_file.hpp"
#include "ripples/io/run_output.hpp"

namespace ripples {

namespace {

namespace fs = std::filesystem;

bool has_space(const std::string& s) {
  for (char c : s)
    if (std::isspace(static_cast<unsigned char>(c)) || std::iscntrl(static_cast<unsigned char>(c))) return true;
  return false;
}

// sbatch's --time formats: minutes, minutes:seconds, hours:minutes:seconds, days-hours,
// days-hours:minutes, days-hours:minutes:seconds, or no limit.
bool slurm_time(const std::string& t) {
  static const std::regex form(R"(([0-9]+-)?[0-9]+(:[0-9]+){0,2}|UNLIMITED|INFINITE)");
  return std::regex_match(t, form);
}

// A partition (or a comma-separated list of them) or an account: a plain name.
bool slurm_name(const std::string& n) {
  static const std::regex form(R"([A-Za-z0-9_.,+-]+)");
  return std::regex_match(n, form);
}

}  // namespace

void check_slurm_options(const SlurmOptions& o) {
  const char* time_forms = "MM, MM:SS, HH:MM:SS, D-HH, D-HH:MM or D-HH:MM:SS, e.g. 2:00:00";
  if (!o.time.empty() && !slurm_time(o.time))
    config_fail("--slurm-time {}: not a Slurm time limit ({})", o.time, time_forms);
  if (!slurm_time(o.gather_time))
    config_fail("--slurm-gather-time {}: not a Slurm time limit ({})", o.gather_time, time_forms);
  if (!o.partition.empty() && !slurm_name(o.partition))
    config_fail("--slurm-partition '{}': not a partition name (letters, digits, _ . , + -)", o.partition);
  if (!o.account.empty() && !slurm_name(o.account))
    config_fail("--slurm-account '{}': not an account name (letters, digits, _ . , + -)", o.account);
  if (o.cpus < 1 || o.cpus > 4096) config_fail("--slurm-cpus {}: expected 1 to 4096 cores a task", o.cpus);
  for (const std::string& e : o.extra)
    if (e.size() < 2 || e[0] != '-' || has_space(e))
      config_fail("--sbatch '{}': expected one sbatch option without spaces, e.g. --sbatch=--qos=long", e);
}

std::string shell_quote(const std::string& word) {
  std::string q = "'";
  for (char c : word) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

namespace {
fs::path slurm_dir(const SlurmStudy& s) { return fs::absolute(fs::path(s.dir) / "slurm").lexically_normal(); }

std::string command_line(const SlurmStudy& s, const std::string& last) {
  std::string line;
  for (const std::string& w : s.command) line += shell_quote(w) + " ";
  return line + last;
}
}  // namespace

std::string slurm_batch_script(const SlurmStudy& s, const SlurmOptions& o, const std::string& stage) {
  const bool array = stage == "array", gather = stage == "gather";
  if (!array && !gather && stage != "spin-up") throw std::invalid_argument("slurm_batch_script: stage " + stage);
  const std::string logs = (slurm_dir(s) / "logs").string();
  std::string t = "#!/bin/bash\n";
  t += fmt::format("#SBATCH --job-name=ripples-{}{}\n", s.name, array ? "" : "-" + stage);
  if (array) t += fmt::format("#SBATCH --array=0-{}\n", s.points - 1);
  t += fmt::format("#SBATCH --output={}/{}\n", logs, array ? "array-%A_%a.out" : stage + "-%j.out");
  // The gather step reads the runs' files: one core; a run (a point, the spin-up) gets --slurm-cpus.
  t += fmt::format("#SBATCH --ntasks=1\n#SBATCH --cpus-per-task={}\n", gather ? 1 : o.cpus);
  const std::string& time = gather ? o.gather_time : o.time;
  if (!time.empty()) t += fmt::format("#SBATCH --time={}\n", time);
  if (!o.partition.empty()) t += fmt::format("#SBATCH --partition={}\n", o.partition);
  if (!o.account.empty()) t += fmt::format("#SBATCH --account={}\n", o.account);
  for (const std::string& e : o.extra) t += fmt::format("#SBATCH {}\n", e);
  if (array)
    t += fmt::format(
        "# Task i of the array runs point i (0 to {}) of `ripples {}` in {}, as a run on one machine\n"
        "# would run it (the same run folder); a finished point is skipped and an interrupted one\n"
        "# continued from its checkpoint, so submitting the array again runs only the points not\n"
        "# finished (docs/cluster.md).\n",
        s.points - 1, s.name, s.dir);
  else if (gather)
    t += fmt::format("# After every point: the summary and fit of `ripples {}` in {}, as a run on one machine\n"
                     "# writes them (docs/cluster.md).\n",
                     s.name, s.dir);
  else
    t += fmt::format("# Before the array: the spin-up run of `ripples {}` in {}, whose final state every point\n"
                     "# starts from (skipped once it has finished; docs/cluster.md).\n",
                     s.name, s.dir);
  t += "set -eu\n";
  t += "cd " + shell_quote(s.workdir) + "\n";
  t += gather ? "export OMP_NUM_THREADS=1\n" : "export OMP_NUM_THREADS=\"${SLURM_CPUS_PER_TASK:-1}\"\n";
  const std::string last = array ? "--point \"$SLURM_ARRAY_TASK_ID\"" : gather ? "--gather" : "--spin-up-only";
  t += "exec " + command_line(s, last) + "\n";
  return t;
}

std::string slurm_submit_script(const SlurmStudy& s) {
  std::string t = fmt::format(
      "#!/usr/bin/env bash\n"
      "# Submits `ripples {}` in {} to Slurm (docs/cluster.md): {}the job array of its {} points,\n"
      "# then the gather step, each once the one before has succeeded (--dependency=afterok). Run it\n"
      "# again to resume: the finished points are skipped, interrupted ones continued from their\n"
      "# checkpoints. Options given to it go to every sbatch.\n"
      "set -euo pipefail\n"
      "here=$(cd \"$(dirname \"$0\")\" && pwd)\n"
      "# sbatch --parsable prints the job id (\"id;cluster\" on a multi-cluster set-up).\n"
      "submit() {{ local id; id=$(sbatch --parsable \"$@\"); echo \"${{id%%;*}}\"; }}\n",
      s.name, s.dir, s.spin_up ? "the spin-up run, " : "", s.points);
  if (s.spin_up) {
    t += "spin_up=$(submit \"$@\" \"$here/spin-up.sbatch\")\n";
    t += "array=$(submit \"$@\" --dependency=afterok:\"$spin_up\" \"$here/array.sbatch\")\n";
  } else {
    t += "array=$(submit \"$@\" \"$here/array.sbatch\")\n";
  }
  t += "gather=$(submit \"$@\" --dependency=afterok:\"$array\" \"$here/gather.sbatch\")\n";
  t += fmt::format("echo \"submitted: {}array job $array ({} points), gather job $gather after it; Slurm's "
                   "logs in $here/logs\"\n",
                   s.spin_up ? "spin-up job $spin_up, " : "", s.points);
  return t;
}

int write_slurm_scripts(const SlurmStudy& s, const SlurmOptions& o) {
  check_slurm_options(o);
  if (s.points == 0) config_fail("{} --slurm: the study has no points", s.name);
  const fs::path d = slurm_dir(s);
  // The paths go into #SBATCH lines, which sbatch splits at spaces.
  if (has_space(d.string()))
    config_fail("{} --slurm: the output folder {} has a space in its path, which #SBATCH --output cannot take", s.name,
                d.string());
  fs::create_directories(d / "logs");
  auto write = [&](const std::string& file, const std::string& text) {
    const fs::path p = d / file;
    std::ofstream f(p);
    f << text;
    f.close();
    if (!f) throw IoError(fmt::format("{} --slurm: cannot write {}", s.name, p.string()));
    ::chmod(p.c_str(), 0755);
  };
  write("array.sbatch", slurm_batch_script(s, o, "array"));
  write("gather.sbatch", slurm_batch_script(s, o, "gather"));
  if (s.spin_up) write("spin-up.sbatch", slurm_batch_script(s, o, "spin-up"));
  write("submit.sh", slurm_submit_script(s));
  fmt::print("{} --slurm: nothing run; wrote {}/: array.sbatch (a job array of {} points, 0 to {}), gather.sbatch "
             "(the summary and fit after them){}, submit.sh\nsubmit with: bash {}/submit.sh  (again to resume: "
             "finished points are skipped, interrupted ones continued)\n",
             s.name, d.string(), s.points, s.points - 1, s.spin_up ? ", spin-up.sbatch (the spin-up run, first)" : "",
             d.string());
  if (s.points > 1000)
    fmt::print("note: {} points: many clusters limit an array to 1000 tasks (MaxArraySize; scontrol show config)\n",
               s.points);
  return 0;
}

}  // namespace ripples
