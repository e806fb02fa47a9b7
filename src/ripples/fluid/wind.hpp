// The wind and its two-way coupling with the grains (docs/model.md "Fluid", "Fluid forces on a grain",
// "Bed elevation").
//
// Each DEM step, apply_forces() adds drag and Archimedes forces to every free grain, with the
// fluid velocity taken at the grain's height above the local bed, zeta = z - Z(x), and bins the
// horizontal force by zeta. Every n_f steps, end_step() folds those samples into a running average
// of tau_p(zeta) = (1/A) sum over grains above zeta of (f_drag,x + f_Arch,x), updates the bed
// elevation Z(x) from the grain volume per column, and solves the fluid column again.
// The averages are exponential with time constant T_avg (weight n_f dt / T_avg per solve).
#pragma once

#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include "ripples/core/grains.hpp"
#include "ripples/physics/drag_law.hpp"
#include "ripples/physics/fluid_column.hpp"
#include "ripples/physics/wind_numerics.hpp"

namespace ripples {

class StateOut;
class StateIn;

// The control parameters in simulation units.
struct WindParams {
  real density_ratio = 500;  // s
  real reynolds = 22;        // R
  real u_star = 0;           // target shear velocity [sqrt(g d)]
  real rho_f() const;        // (6/pi) / s  [m/d^3] (grain density 6/pi: m is the mass of a d-grain)
  real nu() const;           // sqrt(s - 1) / R  [d sqrt(g d)]
  real shields() const;      // u_*^2 / (s - 1)
};

// How u_* is driven in time from when the wind is switched on: for the first spin_up_time at
// spin_up_u_star, then rising linearly from 0 over ramp_time (0: at once) to the target u_*.
// Part of the wind's state: set_u_star replaces it with a steady u_*, a checkpoint restores it.
struct WindForcing {
  real ramp_time = 0;       // [sqrt(d/g)]
  real spin_up_u_star = 0;  // [sqrt(g d)]
  real spin_up_time = 0;    // [sqrt(d/g)]
};

// Everything the wind is built from, in simulation units (setup/params.hpp makes it from a case's
// [wind] table; docs/config.md documents each key).
struct WindSettings : WindNumerics {
  WindParams control;      // s, R and the target u_*
  WindForcing forcing;
};

class Wind {
 public:
  // Several ranks (a domain decomposition): sums a per-cell array over the ranks in place, with
  // the same result on every rank, so that every rank solves the same column. The wind calls it
  // on its grain-borne bins before each solve and on the column volumes of Z(x); the grains it
  // is handed are then each rank's own (Grains::owned). Empty: one rank, nothing to sum.
  using RankSum = std::function<void(std::span<real>)>;

  // phi_b: bed volume fraction for Z(x); bed_surface: height of the initial bed surface (the
  // column starts cfg.column_depth below it, inside the bed: grains deeper than that see no
  // wind); dt: the DEM time step; gravity: g (buoyancy rho_f g).
  // t_on: the time the wind is switched on (the ramp starts there). Throws std::runtime_error if
  // the box leaves no room for the column above its bottom.
  Wind(const WindSettings& cfg, real lx, real height, real phi_b, real bed_surface, real dt,
       real gravity, const Grains& g, real t_on = 0, RankSum rank_sum = {});
  // Restores a wind saved by save_state, as it was then, bit for bit (no start-up solve). cfg, lx,
  // dt and gravity are those of the run (the derived constants are recomputed from them); the
  // saved grid and arrays must have the sizes cfg gives (IoError naming the checkpoint otherwise).
  Wind(const WindSettings& cfg, real lx, real dt, real gravity, const StateIn& state, RankSum rank_sum = {});
  // Everything that evolves: the fluid profiles, the running averages and the sums since the last
  // solve, Z(x), the counters and u_* (docs/restart.md).
  void save_state(StateOut& state) const;
  // Several ranks: the grain-borne sums since the last solve are each rank's part of the total
  // that save_state writes (a collective then). A run resumed on as many ranks restores each
  // rank's part (append_rank_part when saving, read_rank_part: the numbers it used); on another
  // number of ranks rank 0 keeps the total and the others clear theirs (clear_rank_part).
  void append_rank_part(std::vector<real>& out) const;
  std::size_t read_rank_part(std::span<const real> in);
  void clear_rank_part();
  // Forgets the samples taken so far (the forces evaluated when the wind is switched on).
  void discard_samples();

  real u_star_at(real t) const;  // with the ramp
  // Adds the fluid forces to the free grains and samples the grain-borne stress.
  void apply_forces(Grains& g);
  // After the step that ended at time t: every n_f steps, update the averages and solve.
  void end_step(const Grains& g, real t);

  const WindParams& params() const { return params_; }
  const std::vector<real>& z() const { return z_; }  // fluid nodes: height z - Z(x) [d]
  const std::vector<real>& u() const { return u_; }          // [sqrt(g d)]
  const std::vector<real>& l() const { return l_; }          // mixing length [d]
  const std::vector<real>& tau_p() const { return tau_p_; }  // [m g / d^2] per unit area
  const std::vector<real>& tau_f() const { return tau_f_; }
  const std::vector<real>& bed_elevation() const { return bed_z_; }  // Z at column centres [d]
  real column_width() const { return lx_ / static_cast<real>(bed_z_.size()); }
  real phi_b() const { return phi_b_; }
  real time_on() const { return t_on_; }  // when the wind was switched on (the ramp or spin-up starts there)
  real current_u_star() const { return u_star_now_; }
  // Changes the target shear velocity (from the next solve on; the ramp no longer applies).
  void set_u_star(real u_star);

  // An independent check of the coupling: the grain-borne stress measured from the forces
  // actually applied, (1/A) sum over grains above z of (f_drag,x + f_Arch,x), binned by volume
  // like the solver's inputs and averaged per step since reset_measured_stress().
  void reset_measured_stress();
  std::vector<real> measured_tau_p() const;
  std::uint64_t solves() const { return solves_; }
  std::uint64_t shots() const { return shots_; }  // column integrations in all solves so far

 private:
  std::size_t cell_of(real zeta) const;  // fluid cell [z_k, z_k+1) holding zeta (clamped)
  std::size_t cell_above_uniform(real zeta) const;  // the same, for zeta >= z_uniform_top_
  // Fluid force on free grain i (drag, Archimedes) at height zeta = z - Z(x) above the bed, for
  // any grain (apply_forces takes a shortcut, Deep, for those wholly below the column). Bins its
  // linearised horizontal drag (slope S, intercept B) and its volume over the cells it spans, in
  // proportion to its volume in each (the coupled solve, physics/coupled_column.hpp, needs them).
  // applied (may be null): the actual horizontal force, binned the same way.
  Force2 column_force(const Grains& g, std::size_t i, real zeta, real* slope, real* intercept, real* volume,
                      real* applied) const;
  struct Deep;  // what zeta and the forces below the column need (wind.cpp)
  Deep deep_params() const;
  // The instantaneous linearised drag of the grains as they are, folded in with weight w.
  void sample_all(const Grains& g, real w);
  void fold(real w);
  void measure_bed(const Grains& g, bool first);
  static constexpr int kStartIterations = 6;  // Newton iterations of the start-up solve
  static constexpr std::size_t kMaxCachedCells = 64;  // slab volumes kept per grain in column_force
  real z_bottom_ = 0;
  real inv_dz_ = 0;  // 1 / cfg_.dz
  real z_uniform_top_ = 0;  // z_[n_uniform_ - 1], the top of the uniform part
  void solve();
  // Derived from u_ and dtau_f_ after each solve (and on restore): per cell k, the mean of u at its
  // two nodes and d tau_f / dz, interleaved (2k, 2k + 1) for column_force.
  void update_cell_fluid();
  template <class Self, class F>
  static void rank_part_arrays(Self& w, F&& f);  // the sums since the last solve, by name
  std::vector<real> cell_fluid_;
  template <class Self, class F>
  static void node_arrays(Self& w, F&& f);  // the per-node state arrays, by name

  WindNumerics cfg_;   // the coupling, column and Z(x) settings it was built with
  WindParams params_;  // s, R and the target u_* now
  WindForcing forcing_;  // the schedule now
  FluidParams fluid_;
  DragParams drag_;
  real lx_, phi_b_, gravity_, weight_, t_on_;
  real u_star_now_ = 0;
  std::size_t n_uniform_ = 0;  // nodes of the uniform part of the grid
  std::vector<real> z_, u_, l_, tau_p_, tau_f_, dtau_f_;
  // Per cell: the linearised drag and the grain volume, summed over the steps since the last
  // solve, and their running averages per step (volume as a volume fraction).
  std::vector<real> slope_sum_, intercept_sum_, volume_sum_;
  std::vector<real> slope_avg_, intercept_avg_, phi_avg_;
  std::size_t top_cell_ = 0;  // highest cell holding grains in the averages
  std::vector<real> applied_sum_;  // actual horizontal fluid force per cell, summed
  std::uint64_t applied_steps_ = 0;
  std::vector<real> column_volume_, bed_now_, bed_z_;
  std::uint64_t steps_since_solve_ = 0, solves_ = 0, shots_ = 0;
  // Threaded apply_forces: the per-cell sums of threads 1.. (slope, intercept, volume, applied for
  // each, 4 x cells per thread), added to the shared sums in thread order (deterministic).
  std::vector<real> thread_bins_;
  std::vector<real> zeta_;  // apply_forces: each grain's zeta = z - Z(x), from its first pass
  RankSum rank_sum_;
  std::vector<real> rank_buffer_;  // the three bins of fold, summed over the ranks in one call
};

}  // namespace ripples
