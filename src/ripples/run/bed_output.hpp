// Analyzer of the bed profile Z(x, t) (analysis/bed_analysis.hpp), sampled with the wind's
// profiles (output.profile_interval). Time series in the run file:
//   /bed_analysis/time (T)
//   /bed_analysis/wavelength_mode (T)            L / m of the dominant Fourier mode [d]
//   /bed_analysis/wavelength_autocorrelation (T) from the autocorrelation (0: no pattern) [d]
//   /bed_analysis/amplitude (T)                  sqrt(2) rms of Z [d]
//   /bed_analysis/dominant_mode (T)              its mode number m
//   /bed_analysis/mode_amplitude, mode_phase (T) |Z^| x 2 and phase of the sine bed's mode, else
//                                                of each sample's dominant mode
// and at the end, /bed_analysis/summary/{followed_mode, speed_phase, speed_spacetime,
// growth_rate} (value, error): the speed c from the phase drift of the followed mode m_f and from
// the shifts between successive profiles, and the growth rate sigma of m_f. m_f is the sine bed's
// mode (bed.shape = "sine"), else the mode that emerged (emerged_mode: the largest power of
// Z - Z(t0) over the last tenth of the profiles), whose series over every sample are then
// /bed_analysis/summary/{mode_amplitude, mode_phase} (T). A sine bed's summary also holds
// roughness_floor (sigma, c): the floor the bed's roughness sets on both (roughness_floor).
#pragma once

#include <limits>
#include <vector>

#include "ripples/analysis/bed_analysis.hpp"
#include "ripples/analysis/statistics.hpp"
#include "ripples/config/config.hpp"
#include "ripples/io/run_output.hpp"
#include "ripples/engine/simulation.hpp"
#include "ripples/run/analyzer.hpp"

namespace ripples {

class StateOut;
class StateIn;

struct BedSummary {
  std::size_t mode = 0;
  real wavelength = 0;
  MeanError speed_phase, speed_spacetime, growth_rate;
  // A flat bed's followed mode against the roughness around it (mode_significance); trials = 0
  // on a sine bed.
  ModeSignificance emergence;
  // A sine bed's: the floor its roughness sets on growth_rate and speed_phase (roughness_floor;
  // NaN when not known, and on a flat bed).
  RoughnessFloor floor{std::numeric_limits<real>::quiet_NaN(), std::numeric_limits<real>::quiet_NaN()};
};

// Z(x, t) every output.profile_interval and its analysis (the followed mode's amplitude and phase,
// the spectra); at the end the fits of its speed and growth rate.
class BedRecorder final : public Analyzer {
 public:
  BedRecorder(const Config& cfg, RunOutput& out);
  void sample(const RunView& run);
  const char* name() const override { return "bed_recorder"; }
  // Fits over the samples at t >= from (the speed and the growth rate); writes the summary.
  BedSummary finish(real from);
  // finish(output.average_start), and its log lines.
  void end_of_run(const RunEnd& end) override;

 protected:
  void record(const RunView& run) override { sample(run); }
  // Checkpoint: the profiles sampled so far (the fits at the end need them all).
  void save_state(StateOut& s) const override;
  void load_state(const StateIn& s) override;

 private:
  const Config& cfg_;
  RunOutput& out_;
  std::vector<real> t_;
  std::vector<std::vector<real>> z_;
};

}  // namespace ripples
