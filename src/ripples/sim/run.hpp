// The driver of `ripples run` and `ripples bed`: sets up the grains, steps the simulation and
// schedules the analyzers (time series, snapshots, tracks, progress lines).
#pragma once

#include <string>

#include "ripples/analysis/bed_profile.hpp"
#include "ripples/config/config.hpp"
#include "ripples/core/grains.hpp"

namespace ripples {

struct RunResult {
  std::string dir, run_file, bed_file;
  std::uint64_t steps = 0;
  real sim_time = 0, wall_seconds = 0;
};

// Builds (or loads) the bed, saves it as <dir>/bed.h5 with the effective configuration as
// <dir>/config.toml, runs for cfg.time.duration and writes <dir>/run.h5 (+ run.xdmf).
RunResult run_case(const Config& cfg);

// phi_b (for Z(x) and q_s) and the bed surface of the initial grains: measured, phi_b replaced by
// wind.bed_volume_fraction if given; {1, 0} without wind or bed following. Throws ConfigError for
// a bed with no bulk to measure.
BedMeasure initial_bed_measure(const Config& cfg, const Grains& g);

// Builds the bed of cfg and saves it to path; returns the number of grains.
std::size_t make_bed(const Config& cfg, const std::string& path);

}  // namespace ripples
