// `ripples threshold`: runs of one case at several u_* (a sweep, resumable; optionally all started
// from the final state of one spin-up run, in transport), the fit of q_s = A (u_* - u_th)^2
// (analysis/threshold_fit) written to DIR/threshold.toml (docs/transport.md).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "ripples/analysis/threshold_fit.hpp"
#include "ripples/studies/sweep.hpp"

namespace ripples {

// threshold.toml: density_ratio, reynolds, u_threshold = [value, error], the fit and its points
// (read back by config/threshold_file.hpp).
std::string threshold_toml(const ThresholdFit& fit, real density_ratio, real reynolds);

// Returns the exit code (3 if a run failed). executable: the ripples binary the runs are started with.
// step: all of it, or one step of it (a point, the gather, the spin-up run alone, the Slurm scripts);
// a point needs the spin-up run finished.
int run_threshold(const std::string& case_file, const std::string& dir, const std::vector<double>& u_stars,
                  std::optional<double> duration, std::size_t jobs, std::optional<double> spin_up,
                  double spin_up_duration, const std::string& executable, const StudyStep& step = {});

}  // namespace ripples
