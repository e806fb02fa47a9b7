// Analyzer of the wind: records the fluid and grain profiles, Z(x, t) and their time averages in
// the run file (layout below), and the control parameters with their physical values.
//   attrs on /: density_ratio, reynolds, u_star, shields, rho_f, nu, phi_b (+ physical units of a
//               preset: d_m, time_unit_s, velocity_unit_m_per_s, u_star_m_per_s)
//   /profiles/z (Nz)            fluid nodes, height above the local bed [d]
//   /profiles/time (T)          sample times
//   /profiles/{u, l, tau_p, tau_f} (T, Nz)  wind speed, mixing length, grain and fluid shear stress
//   /profiles/phi_z (Nb), /profiles/phi (T, Nb)  grain volume fraction against z - Z(x), 0-100 d
//   /profiles_mean/{u, l, tau_p, tau_f, phi}   their averages over the samples at t >= average_start
//   /bed_elevation/x (Nc), /bed_elevation/time (T), /bed_elevation/Z (T, Nc)
#pragma once

#include <vector>

#include "ripples/config/config.hpp"
#include "ripples/io/checkpoint.hpp"
#include "ripples/io/run_output.hpp"
#include "ripples/engine/simulation.hpp"
#include "ripples/run/analyzer.hpp"

namespace ripples {

// The wind's profiles u, l, tau_p, tau_f and phi (z - Z(x)) every output.profile_interval, and
// their means from output.average_start.
class WindRecorder final : public Analyzer {
 public:
  // In a resumed run it is constructed the same way: the arrays and attributes it writes exist
  // and RunOutput checks them instead (run_output.hpp).
  WindRecorder(const Config& cfg, const Wind& wind, RunOutput& out);
  const char* name() const override { return "wind_recorder"; }
  void sample(const RunView& run);  // one row of every profile, and the running means
  void finish();                        // writes the means
  void end_of_run(const RunEnd&) override { finish(); }

 protected:
  void record(const RunView& run) override { sample(run); }
  // The sums of the time-averaged profiles and their sample count (checkpoint part
  // "wind_recorder"; the pattern for every recorder, see io/checkpoint.hpp).
  void save_state(StateOut& state) const override;
  void load_state(const StateIn& state) override;

 private:
  void volume_fraction(const RunView& run);

  const Config& cfg_;
  RunOutput& out_;
  real phi_dz_ = 0.25;
  std::vector<real> phi_;
  std::vector<std::vector<real>> sums_;  // u, l, tau_p, tau_f, phi
  std::size_t samples_in_mean_ = 0;
};

}  // namespace ripples
