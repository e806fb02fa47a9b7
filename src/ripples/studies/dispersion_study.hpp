// `ripples dispersion`: sine beds of several modes at one wind (a sweep, resumable), each run's growth
// rate and speed of its mode with the floor the bed's roughness sets on them, and the fits of
// sigma(k) (analysis/dispersion_fit) written to DIR/dispersion.toml (docs/ripples.md).
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "ripples/analysis/dispersion_fit.hpp"
#include "ripples/config/toml_file.hpp"
#include "ripples/studies/sweep.hpp"

namespace ripples {

// speeds (optional, one per point, same order; GrowthPoint's sigma fields holding c and its
// error): each mode's propagation speed from its phase drift, written beside its growth rate.
// Each point's error parts (fit_error, floor) are written beside it when it has a floor, and its
// pull.
// other (optional): the k^2 - k^4 form's fit, written as the table [k2_k4].
// dispersion_table: the table (toml++); dispersion_toml: its text with the header that explains it.
toml::table dispersion_table(const DispersionFit& fit, std::span<const GrowthPoint> points, MeanError erosion_rate,
                             MeanError q_s, std::span<const GrowthPoint> speeds = {}, const K2K4Fit* other = nullptr);
std::string dispersion_toml(const DispersionFit& fit, std::span<const GrowthPoint> points, MeanError erosion_rate,
                            MeanError q_s, std::span<const GrowthPoint> speeds = {}, const K2K4Fit* other = nullptr);

// The sweep over modes (x seeds) of the case in case_file ("" for the built-in case) into dir, then
// the fit of its finished runs and of the --with folders' (runs at the same wind); flat_bed: a run
// from a flat bed whose emerged wavelength is compared with the most unstable one. executable: the
// ripples binary the runs are started with. step: all of it or one step (a point, the gather = the
// fit with the summary table, the Slurm scripts). Returns the exit code (3 if a run failed).
int run_dispersion(const std::string& case_file, const std::string& dir, const std::vector<int>& modes,
                   double amplitude, std::optional<double> duration, std::size_t jobs, const std::string& flat_bed,
                   const std::vector<std::uint64_t>& seeds, const std::vector<std::string>& with, bool fit_only,
                   const std::string& executable, const StudyStep& step = {});

}  // namespace ripples
