// A study (`ripples sweep`, `threshold`, `dispersion`) as Slurm jobs (docs/cluster.md): a job array
// whose task i runs point i of the study (the command with `--point $SLURM_ARRAY_TASK_ID`), a gather
// job after it (`--gather`: the summary and fit of a local run) and a submit.sh that chains them
// with --dependency=afterok. Nothing here runs a study: this writes text files.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace ripples {

// The #SBATCH options a user sets (`--slurm-time` ...); empty: the line is left out (the cluster's
// default). cpus: --cpus-per-task of each array task, and its OMP_NUM_THREADS.
struct SlurmOptions {
  std::string time;       // each array task's limit, Slurm's format (MM, HH:MM:SS, D-HH, ...)
  std::string gather_time = "30:00";  // the gather job's limit (it reads the runs' files)
  std::string partition, account;
  std::size_t cpus = 1;
  std::vector<std::string> extra;  // other sbatch options, each as sbatch takes it ("--qos=long")
};

// ConfigError naming the option when a value is not one sbatch takes (or one that would break a
// #SBATCH line: whitespace, quotes).
void check_slurm_options(const SlurmOptions& o);

// What the study's jobs run: its command line as given (argv, without the --slurm options, the
// executable first, paths as given), run from `workdir` (where it was given).
struct SlurmStudy {
  std::string name;                  // "sweep", "threshold", "dispersion": the jobs' names
  std::string dir;                   // the study's output folder
  std::size_t points = 0;            // the array's size
  std::vector<std::string> command;  // the study's command line
  std::string workdir;               // absolute
  bool spin_up = false;              // a first job (`--spin-up-only`) the array waits for
};

// The text of the batch scripts and of submit.sh (pure; write_slurm_scripts writes them).
// stage: "array", "gather" or "spin-up".
std::string slurm_batch_script(const SlurmStudy& s, const SlurmOptions& o, const std::string& stage);
std::string slurm_submit_script(const SlurmStudy& s);

// Writes DIR/slurm/{array,gather[,spin-up]}.sbatch, DIR/slurm/submit.sh and makes DIR/slurm/logs
// (Slurm's output files of the jobs); prints how to submit. Returns 0 (the exit code).
int write_slurm_scripts(const SlurmStudy& s, const SlurmOptions& o);

// A shell word: the text in single quotes (a quote inside as '\'').
std::string shell_quote(const std::string& word);

}  // namespace ripples
