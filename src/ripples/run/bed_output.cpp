#include "ripples/run/bed_output.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <span>
#include <stdexcept>

#include <fmt/format.h>

#include "ripples/analysis/bed_analysis.hpp"
#include "ripples/io/checkpoint.hpp"

namespace ripples {

BedRecorder::BedRecorder(const Config& cfg, RunOutput& out) : Analyzer(cfg.output.profile_interval), cfg_(cfg), out_(out) {}

void BedRecorder::sample(const RunView& run) {
  const std::vector<real>& z = run.wind->bed_elevation();
  const real L = cfg_.domain.lx;
  const Mode dom = dominant_mode(z, L);
  const std::size_t mf = cfg_.bed.shape == BedShape::sine ? static_cast<std::size_t>(cfg_.bed.wavenumber_mode) : dom.m;
  const Mode followed = mf < z.size() / 2 ? mode(z, L, mf) : dom;
  out_.append_value("/bed_analysis/time", run.time);
  out_.append_value("/bed_analysis/wavelength_mode", dom.wavelength);
  out_.append_value("/bed_analysis/wavelength_autocorrelation", autocorrelation_wavelength(z, L));
  out_.append_value("/bed_analysis/amplitude", rms_amplitude(z));
  out_.append_value("/bed_analysis/dominant_mode", static_cast<real>(dom.m));
  out_.append_value("/bed_analysis/mode_amplitude", followed.amplitude);
  out_.append_value("/bed_analysis/mode_phase", followed.phase);
  t_.push_back(run.time);
  z_.push_back(z);
}

void BedRecorder::save_state(StateOut& s) const {
  s.put("time", std::span<const real>(t_));
  s.put("profiles", z_);
}

void BedRecorder::load_state(const StateIn& s) {
  t_ = s.get_reals("time");
  z_ = s.get_lists("profiles");
  if (z_.size() != t_.size()) s.fail("profiles and time differ in length");
  // The fits at the end of the run (speed, growth rate) need increasing times.
  for (std::size_t i = 0; i < t_.size(); ++i)
    if (!std::isfinite(t_[i]) || (i > 0 && !(t_[i] > t_[i - 1])))
      s.fail(fmt::format("time[{}] = {} does not follow time[{}] = {}: the profiles' times must increase", i, t_[i],
                         i == 0 ? 0 : i - 1, i == 0 ? real(0) : t_[i - 1]));
  // Each profile is the wind's bed elevation, one value a column (fluid/wind.cpp): the fits at the
  // end of the run compare them column by column.
  const auto columns = std::max<std::size_t>(1, static_cast<std::size_t>(std::llround(cfg_.domain.lx / cfg_.wind.bed_dx)));
  for (std::size_t i = 0; i < z_.size(); ++i)
    if (z_[i].size() != columns)
      s.fail(fmt::format("profile {} has {} values, not the {} columns of the bed (domain.lx / wind.bed_dx)", i,
                         z_[i].size(), columns));
}

BedSummary BedRecorder::finish(real from) {
  BedSummary s;
  // The samples fitted are those from `from` on: a suffix of the record (the times increase).
  std::size_t i0 = 0;
  while (i0 < t_.size() && t_[i0] + 1e-9 < from) ++i0;
  if (t_.size() - i0 < 3) return s;
  const real L = cfg_.domain.lx;
  if (cfg_.bed.shape == BedShape::sine) {
    s.mode = static_cast<std::size_t>(cfg_.bed.wavenumber_mode);
  } else {
    // The pattern that emerged: the mode of largest power of Z - Z(t0) over the last tenth of all
    // the profiles (not the dominant mode of Z, which on a poured bed is its box-scale bump).
    const std::size_t last = emergence_window(z_.size());
    // With whether it stands out of the roughness or is only the largest of many noisy modes.
    const Emergence e = emergence(z_.front(), std::span(z_).subspan(z_.size() - last), L);
    s.mode = e.mode.m;
    s.emergence = e.significance;
    out_.write_array("/bed_analysis/summary/emergence",
                     std::vector<real>{s.emergence.ratio, s.emergence.false_alarm, static_cast<real>(s.emergence.band),
                                       static_cast<real>(s.emergence.trials)});
  }
  if (s.mode == 0 || s.mode >= z_.back().size() / 2) return s;
  s.wavelength = L / static_cast<real>(s.mode);
  // The followed mode at every sample; the fits take the suffix.
  std::vector<real> phase, amp;
  for (const auto& r : z_) {
    const Mode m = mode(r, L, s.mode);
    phase.push_back(m.phase);
    amp.push_back(m.amplitude);
  }
  const std::span<const real> t = std::span(t_).subspan(i0), ph = std::span(phase).subspan(i0),
                              a = std::span(amp).subspan(i0);
  const real k = 2 * std::numbers::pi_v<real> / s.wavelength;
  s.speed_phase = phase_speed(t, ph, k);
  s.speed_spacetime = spacetime_speed(t, std::span(z_).subspan(i0), L);
  bool positive = true;
  for (real v : a) positive = positive && v > 0;
  if (positive) s.growth_rate = growth_rate(t, a);
  if (cfg_.bed.shape == BedShape::sine) {
    real mean_amp = 0;
    for (real v : a) mean_amp += v / static_cast<real>(a.size());
    s.floor = roughness_floor(z_[i0], z_.back(), s.mode, mean_amp, t.back() - t.front(), L);
    out_.write_array("/bed_analysis/summary/roughness_floor", std::vector<real>{s.floor.sigma, s.floor.speed});
  }
  out_.write_array("/bed_analysis/summary/followed_mode", std::vector<real>{static_cast<real>(s.mode), s.wavelength});
  if (cfg_.bed.shape != BedShape::sine) {
    // A flat bed's running series hold each sample's dominant mode: the followed one's here.
    out_.write_array("/bed_analysis/summary/mode_amplitude", amp);
    out_.write_array("/bed_analysis/summary/mode_phase", phase);
  }
  out_.write_array("/bed_analysis/summary/speed_phase", std::vector<real>{s.speed_phase.mean, s.speed_phase.error});
  out_.write_array("/bed_analysis/summary/speed_spacetime",
                   std::vector<real>{s.speed_spacetime.mean, s.speed_spacetime.error});
  out_.write_array("/bed_analysis/summary/growth_rate", std::vector<real>{s.growth_rate.mean, s.growth_rate.error});
  // How many independent samples each fit had (n / the residuals' correlation time): under ~20
  // the error is itself uncertain and rather too small (phase_speed, growth_rate).
  out_.write_array("/bed_analysis/summary/independent_samples",
                   std::vector<real>{static_cast<real>(s.growth_rate.n), static_cast<real>(s.speed_phase.n)});
  return s;
}

void BedRecorder::end_of_run(const RunEnd&) {
  const BedSummary b = finish(cfg_.output.average_start);
  if (b.mode > 0)
    fmt::print(stderr, "[bed] mode {} (wavelength {:.1f} d) from t = {}: growth rate {:.3g} +- {:.2g} sqrt(g/d), "
               "speed {:.3g} +- {:.2g} (phase) and {:.3g} +- {:.2g} (space-time) sqrt(g d)\n", b.mode, b.wavelength,
               cfg_.output.average_start, b.growth_rate.mean, b.growth_rate.error, b.speed_phase.mean,
               b.speed_phase.error, b.speed_spacetime.mean, b.speed_spacetime.error);
  if (b.mode > 0 && std::isfinite(b.floor.sigma))
    fmt::print(stderr, "[bed] the bed's roughness sets a floor of +- {:.2g} sqrt(g/d) on the growth rate and +- "
               "{:.2g} sqrt(g d) on the speed (from modes {} +- 1; one bed cannot tell its mode from its roughness "
               "better: ripples dispersion --seeds)\n", b.floor.sigma, b.floor.speed, b.mode);
  // (growth_rate.n = 0: no growth rate was fitted, a mode's amplitude reached 0: no warning for it)
  const std::size_t fewest = b.growth_rate.n > 0 ? std::min(b.growth_rate.n, b.speed_phase.n) : b.speed_phase.n;
  if (b.mode > 0 && fewest < 20)
    fmt::print(stderr, "[bed] the fits had {} and {} independent samples (the residuals stay correlated over many "
               "profiles): their errors are uncertain and rather too small; run longer, or on several beds "
               "(ripples dispersion --seeds)\n", b.growth_rate.n, b.speed_phase.n);
  if (b.emergence.trials > 0)
    fmt::print(stderr, "[bed] mode {} emerged on Z - Z(0) with {:.3g} times the power of the modes around it: "
               "false-alarm probability {:.2g} ({})\n", b.mode, b.emergence.ratio, b.emergence.false_alarm,
               std::isnan(b.emergence.false_alarm) ? "too few modes around it to tell"
               : b.emergence.false_alarm < 0.01 ? "a pattern has emerged"
                                                : "not beyond the largest of the roughness's modes by chance");
}

}  // namespace ripples
