#include "ripples/run/wind_output.hpp"

#include <cmath>

#include "ripples/analysis/bed_profile.hpp"
#include "ripples/physics/bed_elevation.hpp"
#include "ripples/physics/presets.hpp"

namespace ripples {

namespace {
const char* const kNames[] = {"u", "l", "tau_p", "tau_f", "phi"};
constexpr real kPhiExtent = 100;  // [d] height of the volume fraction profile
}

WindRecorder::WindRecorder(const Config& cfg, const Wind& w, RunOutput& out)
    : Analyzer(cfg.output.profile_interval), cfg_(cfg), out_(out) {
  const WindParams& p = w.params();
  out.write_attribute("density_ratio", p.density_ratio);
  out.write_attribute("reynolds", p.reynolds);
  out.write_attribute("u_star", p.u_star);
  out.write_attribute("shields", p.shields());
  out.write_attribute("rho_f", p.rho_f());
  out.write_attribute("nu", p.nu());
  out.write_attribute("phi_b", w.phi_b());
  if (cfg.wind.preset != WindPreset::none) {
    const PhysicalSetting& ps = cfg.wind.preset == WindPreset::earth ? kEarth : kMars;
    out.write_attribute("d_m", ps.length_unit());
    out.write_attribute("time_unit_s", ps.time_unit());
    out.write_attribute("velocity_unit_m_per_s", ps.velocity_unit());
    out.write_attribute("u_star_m_per_s", p.u_star * ps.velocity_unit());
  }
  out.write_array("/profiles/z", w.z());
  const auto nb = static_cast<std::size_t>(std::ceil(std::min<real>(kPhiExtent, cfg.domain.height) / phi_dz_));
  std::vector<real> phi_z(nb);
  for (std::size_t k = 0; k < nb; ++k) phi_z[k] = (static_cast<real>(k) + 0.5) * phi_dz_;
  out.write_array("/profiles/phi_z", phi_z);
  const std::size_t nc = w.bed_elevation().size();
  std::vector<real> xc(nc);
  for (std::size_t c = 0; c < nc; ++c) xc[c] = (static_cast<real>(c) + 0.5) * w.column_width();
  out.write_array("/bed_elevation/x", xc);
  phi_.assign(nb, 0);
  sums_ = {std::vector<real>(w.z().size(), 0), std::vector<real>(w.z().size(), 0),
           std::vector<real>(w.z().size(), 0), std::vector<real>(w.z().size(), 0),
           std::vector<real>(nb, 0)};
}

void WindRecorder::volume_fraction(const RunView& run) {
  // Exact slab volumes of each sphere, in the bed-following coordinate z - Z(x).
  const Grains& g = run.grains;
  const std::vector<real>& bed = run.wind->bed_elevation();
  std::fill(phi_.begin(), phi_.end(), 0);
  accumulate_volume_fraction(
      g, cfg_.domain.lx, phi_dz_, true,
      [&](std::size_t i) { return g.z[i] - bed_elevation_at(bed.data(), bed.size(), cfg_.domain.lx, g.x[i]); },
      phi_);
}

void WindRecorder::sample(const RunView& run) {
  const Wind& w = *run.wind;
  const real t = run.time;
  volume_fraction(run);
  out_.append_value("/profiles/time", t);
  const std::vector<real>* rows[] = {&w.u(), &w.l(), &w.tau_p(), &w.tau_f(), &phi_};
  for (int k = 0; k < 5; ++k) out_.append_array_row(std::string("/profiles/") + kNames[k], *rows[k]);
  out_.append_value("/bed_elevation/time", t);
  out_.append_array_row("/bed_elevation/Z", w.bed_elevation());
  if (t + 1e-12 >= cfg_.output.average_start) {
    for (int k = 0; k < 5; ++k)
      for (std::size_t j = 0; j < rows[k]->size(); ++j) sums_[k][j] += (*rows[k])[j];
    ++samples_in_mean_;
  }
}

void WindRecorder::save_state(StateOut& s) const {
  s.put("samples_in_mean", static_cast<std::uint64_t>(samples_in_mean_));
  for (int k = 0; k < 5; ++k) s.put(std::string("sum_") + kNames[k], std::span<const real>(sums_[k]));
}

void WindRecorder::load_state(const StateIn& s) {
  samples_in_mean_ = static_cast<std::size_t>(s.get_uint("samples_in_mean"));
  for (int k = 0; k < 5; ++k) s.get(std::string("sum_") + kNames[k], sums_[k], sums_[k].size());
}

void WindRecorder::finish() {
  if (samples_in_mean_ == 0) return;
  for (int k = 0; k < 5; ++k) {
    std::vector<real> mean = sums_[k];
    for (auto& v : mean) v /= static_cast<real>(samples_in_mean_);
    out_.write_array(std::string("/profiles_mean/") + kNames[k], mean);
  }
  out_.write_attribute("profiles_mean_samples", static_cast<real>(samples_in_mean_));
}

}  // namespace ripples
