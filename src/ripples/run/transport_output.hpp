// Analyzer of transport: feeds analysis/TransportDiagnostics from the running simulation, writes
// its blocks to the run file and, at the end, the steady-state averages with error bars to the
// run file and to DIR/summary.toml (docs/transport.md).
//   /diagnostics/z (Nz)                    profile bin centres [d] (absolute height)
//   /diagnostics/levels (L)                hop levels [d] (absolute height)
//   /diagnostics/length_edges, height_edges   log bin edges of hop length and hop height [d]
//   /diagnostics/blocks/{time_start, time_end, q_s} (B)
//   /diagnostics/blocks/{phi, flux, volume_fraction, collisions} (B, Nz)
//   /diagnostics/blocks/psi (B, L * Nl), hop_height (B, L * Nh)     level-major
//   /diagnostics/blocks/{erosion, deposition, hop_flux} (B, L * 2)  level-major, (reptation, saltation)
//   /diagnostics/blocks/{short_hops, hops} (B, L)
//   /diagnostics/blocks/{x_erosion, x_deposition, x_hop_flux} (B, L * 2 * Nx)   along x, level-major,
//                                          then population, then x bin (docs/ripples.md)
//   /diagnostics/blocks/x_flux_below, x_bed_below (B, L * Nx), x_flux, x_bed (B, Nx)
//   /diagnostics/x (Nx)                    x bin centres [d]
//   /diagnostics/q_series/{time, q_s} (S)  q_s at every sample, for the steady-state detection
//   /diagnostics/summary/...               means and errors over the steady blocks (see finish)
//   /diagnostics/summary/split/...         the growth-rate split of the followed bed mode
//   /diagnostics/summary/ripple_frame/...  the profiles along x at the bed level, in the mode's frame
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "ripples/analysis/statistics.hpp"
#include "ripples/analysis/transport_diagnostics.hpp"
#include "ripples/config/config.hpp"
#include "ripples/io/run_output.hpp"
#include "ripples/run/analyzer.hpp"
#include "ripples/engine/simulation.hpp"

namespace ripples {

class StateOut;
class StateIn;

// The growth rate and speed of the followed bed mode k (the sine bed's mode, else the dominant mode
// of the grains' bed profile in the last block) split by what moves the sand (docs/ripples.md):
// per block, the complex amplitudes on mode k, at the bed level, of D_pop = deposition_pop -
// erosion_pop (bulk rates: dZ/dt = D) and of the flux below the level F; the block's rate of each
// part is r = D^ / Z^ (below: -i k F^ / Z^), its growth rate Re r and its speed -Im r / k, where
// Z^ is the mode of the grains' bed profile as fitted over the window at the block's mid-time
// (straight lines of log |Z^| and of the unwrapped arg Z^ in t). Means and standard errors over the blocks that start at or after
// output.average_start (those of the bed's own fits). `flux` is the same from the flux of all the
// grains, -i k flux^ / Z^ (mass conservation: dZ/dt = -d flux/dx), and `rest` = flux - total: what
// moves above the level outside the counted hops (the part of a crest above a level that cuts the
// bed, hops under way). `profile` is the mode's growth rate and speed fitted to the blocks' Z^
// (straight lines of log |Z^| and arg Z^ against the blocks' mid-times). `bed_below` is the rate
// of the mode of the grains' bed under the level, Z_<^ (d Z_<^/dt / Z^): the crossings and the flux
// below account for it exactly, so total = bed_below is the check of the bookkeeping, and
// profile - bed_below is the part of the mode above the level.
struct GrowthSplit {
  std::size_t mode = 0, blocks = 0;
  real wavelength = 0, level = 0;  // [d]; the bed level the split is on
  // Growth rates [sqrt(g/d)]: hops = reptation + saltation, total = hops + below.
  MeanError reptation, saltation, below, hops, total, rest, flux, profile;
  MeanError bed_below;  // the rate of the mode of the bed below the level (what total must equal)
  MeanError speed_reptation, speed_saltation, speed_below, speed_total, speed_rest, speed_flux, speed_profile;  // [sqrt(g d)]
  MeanError speed_bed_below;
};

// The split's rates by the names the run file (/diagnostics/summary/split/NAME) and summary.toml
// give them, in their order: f(name, MeanError) for each (one list for every writer).
template <class S, class F>
void growth_split_fields(S& g, F&& f) {
  f("sigma_reptation", g.reptation);
  f("sigma_saltation", g.saltation);
  f("sigma_below", g.below);
  f("sigma_hops", g.hops);
  f("sigma_total", g.total);
  f("sigma_rest", g.rest);
  f("sigma_bed_below", g.bed_below);
  f("sigma_flux", g.flux);
  f("sigma_profile", g.profile);
  f("speed_reptation", g.speed_reptation);
  f("speed_saltation", g.speed_saltation);
  f("speed_below", g.speed_below);
  f("speed_total", g.speed_total);
  f("speed_rest", g.speed_rest);
  f("speed_bed_below", g.speed_bed_below);
  f("speed_flux", g.speed_flux);
  f("speed_profile", g.speed_profile);
}

// The steady-state averages of a run (also what summary.toml holds).
struct TransportSummary {
  bool steady = false;
  real steady_start = 0;          // [sqrt(d/g)] start of the steady part (MSER)
  // The drift test of the q_s samples after steady_start (analysis/statistics drift_test): a
  // significant trend makes the run not steady, whatever MSER says.
  real q_s_drift = 0, q_s_drift_error = 0;  // [d sqrt(g d)] fitted change of q_s over the steady part
  real drift_t = 0, drift_ratio = 2;  // the trend's slope / error, von Neumann's ratio of the 12 block means
  bool drifting = false;
  std::size_t blocks = 0;         // blocks averaged
  real q_s = 0, q_s_error = 0;    // [d sqrt(g d)] from the block means
  real q_s_blocked_error = 0;     // from Flyvbjerg-Petersen blocking of the sample series (a check)
  real z_bed = 0;                 // [d] height of the maximum of phi(z)
  real erosion_rate = 0, erosion_rate_error = 0;  // phi_b: max of phi(z) [sqrt(g d)]
  real level_bed = 0, level_upper = 0;            // [d] hop levels used for psi_b and psi_s
  real reptation_share = 0, reptation_share_error = 0;  // of the hops landing at the bed level, by volume
  real saltation_rate = 0, saltation_rate_error = 0;    // landing rate of saltation at the bed level
  real reptation_rate = 0, reptation_rate_error = 0;
  GrowthSplit split;  // mode 0: none (no bed mode, or fewer than 3 blocks from output.average_start)
};

// The diagnostics' parameters of a run ([diagnostics] of cfg; the hop levels and profiles from the
// initial bed surface).
TransportDiagnosticsParams make_diagnostics_params(const Config& cfg, real phi_b, real bed_surface);

// The transport diagnostics (analysis/transport_diagnostics) every diagnostics.every steps, in
// blocks of diagnostics.block_time, and at the end their steady-state summary.
class TransportRecorder final : public Analyzer {
 public:
  // bed_surface: the initial bed surface [d], the origin of the hop levels. The run's collision
  // log must be on (Simulation::log_collisions(diagnostics.collision_speed)) and cleared.
  TransportRecorder(const Config& cfg, const RunView& run, RunOutput& out, real bed_surface,
                    std::uint64_t expected_samples = 0);
  const char* name() const override { return "transport_recorder"; }
  // The simulation re-sorted its grains (Simulation::on_reorder).
  void reorder(std::span<const std::uint32_t> order) override { diag_.reorder(order); }
  // Closes the last (partial) block if it is at least half a block long, computes and writes the
  // summary (run file and summary.toml in dir); returns it.
  TransportSummary finish(const std::string& dir);
  // finish(end.dir), and its log lines (with the diagnostics' share of the run's wall time).
  void end_of_run(const RunEnd& end) override;
  // Wall time spent in record so far [s] (the cost of the diagnostics).
  double seconds() const { return seconds_; }
  bool uses_collisions() const override { return true; }

 protected:
  // Every step: samples every diagnostics.every steps, closes blocks.
  void record(const RunView& run) override;
  bool due_at_step(std::uint64_t step) const override { return step % every_ == 0; }
  // Checkpoint: the diagnostics' state, the blocks so far and the q_s samples.
  void save_state(StateOut& s) const override;
  void load_state(const StateIn& s) override;

 private:
  void close_block(real t_end);

  const Config& cfg_;
  RunOutput& out_;
  TransportDiagnostics diag_;
  std::uint64_t every_;
  real t_last_, block_start_;
  std::vector<real> q_time_, q_series_;
  std::vector<DiagnosticsBlock> blocks_;
  std::vector<real> block_start_times_;
  double seconds_ = 0;
};

// Steady-state averages of blocks (exposed for the tests).
TransportSummary summarize(const Config& cfg, const TransportDiagnosticsParams& p,
                           std::span<const real> q_time, std::span<const real> q_series,
                           std::span<const real> block_start, std::span<const DiagnosticsBlock> blocks,
                           std::vector<std::pair<std::string, std::vector<real>>>* arrays = nullptr);

std::string summary_toml(const TransportSummary& s);

}  // namespace ripples
