// The paper's transport diagnostics (MODEL.md "What users measure"), accumulated while the run
// goes from per-grain state (no stored trajectories) and handed out in blocks of time.
//
// Every sample (every `diagnostics.every` DEM steps) each free grain of volume V = (pi/6) D^3
// adds, in the bin of height dz holding its centre:
//   phi(z)   += V max(v_z, 0)   vertical flux density (upward), the erosion/deposition rate is its max
//   q(z)     += V v_x           horizontal flux density, integral q_s
// and its slab volumes to the volume fraction profile. A block divides them by phi_b A dz and its
// duration (phi and q are bulk-volume fluxes, like q_s; A = L_x * 1 d).
// Hops: at each level z_k (horizontal lines), a grain that crosses z_k upward starts a hop there
// (its unwrapped x, its apex); when it comes back down through z_k the hop ends with length
// l = x_down - x_up and height h = apex - z_k. psi_k(l) is the volume landing at z_k per unit
// area, time and hop length, so that its integral over l is the downward flux through z_k, equal
// to phi(z_k) in steady state. Hops with h < reptation_height are reptation, others saltation;
// each population's take-off (erosion) and landing (deposition) rates are counted per level when
// its hops land (a hop is classified only once its apex is known).
// Collisions: contact-point heights of the contacts that begin (from the contact kernel's log),
// binned by dz; P_coll(z) is their normalised histogram.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "ripples/core/grains.hpp"

namespace ripples {

class StateOut;
class StateIn;

struct TransportDiagnosticsParams {
  real lx = 0;                // [d] periodic length
  real phi_b = 0.6;           // bed volume fraction (bulk normalisation)
  real dz = 0.25;             // [d] profile bin height
  real z_max = 0;             // [d] profiles cover [0, z_max)
  real level_min = 0;         // [d] absolute height of the lowest hop level
  real level_step = 0.5;      // [d]
  std::size_t levels = 1;     // number of hop levels
  real reptation_height = 3;  // [d]
  // Logarithmic bins of hop length and hop height.
  real length_min = 0.1, length_max = 1e4;  // [d]
  std::size_t length_bins = 60;
  real height_min = 0.01, height_max = 1e3;  // [d]
  std::size_t height_bins = 50;
  real level(std::size_t k) const { return level_min + static_cast<real>(k) * level_step; }
};

// Log-spaced bin edges: bins + 1 values from lo to hi.
std::vector<real> log_bin_edges(real lo, real hi, std::size_t bins);

enum Population : std::size_t { kReptation = 0, kSaltation = 1 };

// The rates of one block of time (see the header comment for the normalisation).
struct DiagnosticsBlock {
  real duration = 0;                 // [sqrt(d/g)]
  std::size_t samples = 0;
  real q_s = 0;                      // mean over the samples [d sqrt(g d)]
  std::vector<real> phi;             // (nz) vertical flux density [sqrt(g d)]
  std::vector<real> flux;            // (nz) horizontal flux density [sqrt(g d)]
  std::vector<real> volume_fraction; // (nz)
  std::vector<real> collisions;      // (nz) collisions per unit area, time and height
  std::vector<real> psi;             // (levels x length_bins) [sqrt(g d) / d]
  std::vector<real> hop_height;      // (levels x height_bins) landing rate per unit hop height
  std::vector<real> short_hops;      // (levels) landing rate of hops with l < length_min (or backwards)
  std::vector<real> erosion;         // (levels x 2) take-off rate by population [sqrt(g d)]
  std::vector<real> deposition;      // (levels x 2) landing rate by population
  std::vector<real> hop_flux;        // (levels x 2) horizontal flux carried by the landed hops, sum V l / (phi_b A T)
  std::vector<real> hops;            // (levels) number of hops landed
};

class TransportDiagnostics {
 public:
  TransportDiagnostics(const TransportDiagnosticsParams& p, const Grains& g);

  // One sample of the grains as they are; dt: simulated time since the previous sample.
  // Returns the sample's q_s (MODEL.md: (1/(phi_b A)) sum V u_x).
  real sample(const Grains& g, real dt);
  // The grains were re-ordered (Simulation::on_reorder): grain k is now grain order[k] of before.
  void reorder(std::span<const std::uint32_t> order);
  // Contact-point heights of collisions that happened since the last call.
  void add_collisions(std::span<const real> heights);
  // The block accumulated since the last call (or the start), as rates; starts a new block.
  DiagnosticsBlock take_block();

  // Checkpoint (io/checkpoint.hpp): the per-grain hop state and the open block's sums, bit for bit.
  void save_state(StateOut& s) const;
  void load_state(const StateIn& s);

  const TransportDiagnosticsParams& params() const { return p_; }
  std::size_t profile_bins() const { return nz_; }
  const std::vector<real>& length_edges() const { return length_edges_; }
  const std::vector<real>& height_edges() const { return height_edges_; }

 private:
  std::size_t levels_below(real z) const;  // number of levels at or below z
  void land(std::size_t i, std::size_t k, real volume, real xu);
  static std::size_t log_bin(real v, real lo, real inv_log_step, std::size_t bins);

  TransportDiagnosticsParams p_;
  std::size_t nz_ = 0;
  std::vector<real> length_edges_, height_edges_;
  real inv_log_length_ = 0, inv_log_height_ = 0;
  // Per grain.
  std::vector<real> x_prev_, x_unwrapped_;
  std::vector<std::uint32_t> below_;  // levels at or below the grain at the last sample
  std::vector<real> x_up_, apex_;     // per grain and level: take-off x (NaN: no hop), apex
  std::vector<real> scratch_;         // for reorder
  std::vector<std::uint32_t> scratch_u32_;
  // The block sums by name (checkpoint, reset), const or not with *this.
  template <class Self>
  static auto sums(Self& d) {
    return std::array{std::pair{"phi", &d.phi_},     std::pair{"flux", &d.flux_},   std::pair{"vf", &d.vf_},
                      std::pair{"coll", &d.coll_},   std::pair{"psi", &d.psi_},     std::pair{"hop_h", &d.hop_h_},
                      std::pair{"short", &d.short_}, std::pair{"ero", &d.ero_},     std::pair{"dep", &d.dep_},
                      std::pair{"hop_flux", &d.hop_flux_}, std::pair{"hops", &d.hops_}};
  }
  // Block sums.
  real duration_ = 0, q_sum_ = 0;
  std::size_t samples_ = 0;
  std::vector<real> phi_, flux_, vf_, vf_tmp_, coll_, psi_, hop_h_, short_, ero_, dep_, hop_flux_, hops_;
};

}  // namespace ripples
