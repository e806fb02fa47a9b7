// The paper's transport diagnostics (docs/model.md "What users measure"), accumulated while the run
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
// Along x (Figs. 3b and 4), in Nx bins of width dx = L_x / Nx (`diagnostics.x_bin`,
// rounded to a whole number of bins), per level and population, on the horizontal lines z_k:
//   erosion(x)    += V at the hop's take-off x (wrapped)   } rates per unit length of bed:
//   deposition(x) += V at its landing x                    } / (phi_b W dx T), W = 1 d
//   hop flux(x)   += V |[x_up, x_down] n bin| / dx: the flux the landed hop carried over the bin
//                    (signed, every periodic image), / (phi_b W T); its mean over x is hop_flux
// and, per level, the flux of the grains below it, sampled: flux_below(x) += V u_x dt for the free
// grains under z_k in the bin, / (phi_b W dx T), and the same of all the grains, flux(x); the bed profile of the grains themselves,
// bed(x) = (V(x) / (dx W) - V_total / (L_x W)) / phi_b averaged over the block (Z(x) of docs/model.md on
// these bins, without the wind's running average), and bed_below(x) the same of the grains under
// each level (with its own mean removed). Mass conservation under z_k reads exactly
//   d bed_below/dt = deposition - erosion - d flux_below/dx   (hops counted when they land), so
//   d bed/dt = deposition - erosion (both populations) - d flux_below/dx + d bed_above/dt,
// the last term being the grains above z_k: those in flight (bounded) and, where z_k cuts the
// bed, the crests above it. This is what the growth-rate split rests on.
#pragma once

#include <array>
#include <complex>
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
  real x_bin = 2;  // [d] bin width along x (rounded to a whole number of bins in lx)
  // The volume fraction profile (exact sphere-slab volumes, the costliest part of a sample) at
  // every volume_every-th sample, each weighted by the time since the previous one.
  std::size_t volume_every = 1;
  real level(std::size_t k) const { return level_min + static_cast<real>(k) * level_step; }
};

// Log-spaced bin edges: bins + 1 values from lo to hi.
std::vector<real> log_bin_edges(real lo, real hi, std::size_t bins);

enum Population : std::size_t { kReptation = 0, kSaltation = 1 };

// Complex amplitude of mode m of a profile f sampled at the centres x_j = (j + 1/2) L / N of N
// bins: (2/N) sum_j f_j exp(-i k x_j), k = 2 pi m / L, so that f = A cos(k x + p) gives A e^{i p}
// (exactly, for 1 <= m < N/2). Phases are relative to x = 0.
std::complex<real> project_mode(std::span<const real> f, real length, std::size_t m);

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
  // Along x (Nx bins; see the header comment), index (level * 2 + population) * Nx + bin:
  std::vector<real> x_erosion;       // (levels x 2 x Nx) take-off rate per unit bed length [sqrt(g d)]
  std::vector<real> x_deposition;    // (levels x 2 x Nx) landing rate
  std::vector<real> x_hop_flux;      // (levels x 2 x Nx) flux carried by the landed hops [d sqrt(g d)]
  std::vector<real> x_flux_below;    // (levels x Nx) flux of the grains below the level [d sqrt(g d)]
  std::vector<real> x_flux;          // (Nx) flux of all the grains: d bed/dt = -d x_flux/dx
  std::vector<real> x_bed;           // (Nx) bed profile of the grains, mean over the block [d]
  std::vector<real> x_bed_below;     // (levels x Nx) the same of the grains below each level
};

class TransportDiagnostics {
 public:
  TransportDiagnostics(const TransportDiagnosticsParams& p, const Grains& g);

  // One sample of the grains as they are; dt: simulated time since the previous sample.
  // Returns the sample's q_s (docs/model.md: (1/(phi_b A)) sum V u_x).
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
  std::size_t x_bins() const { return nx_; }
  real x_bin_width() const { return dx_; }

 private:
  std::size_t levels_below(real z) const;  // number of levels at or below z
  // The hop of grain i at level k ends at unwrapped x xu; apex: its highest centre since take-off.
  void land(std::size_t i, std::size_t k, real volume, real xu, real apex);
  static std::size_t log_bin(real v, real lo, real inv_log_step, std::size_t bins);
  real wrap_x(real x) const;
  std::size_t x_bin_of(real x) const;  // bin of x (any real: wrapped)
  // Adds w |[a, b] n bin| / dx to out[bin] for every bin, over all periodic images (b < a: -w).
  void add_segment(real a, real b, real w, real* out) const;

  // x / d, computed as x * (1 / d) where 1 / d is exact (d a power of two, as the default bins
  // and levels are): then the product is the same correctly rounded quotient.
  struct Quotient {
    real d = 1, inv = 1;
    bool product = false;
    explicit Quotient(real divisor = 1);
    real of(real x) const { return product ? x * inv : x / d; }
  };

  TransportDiagnosticsParams p_;
  std::size_t nz_ = 0, nx_ = 1;
  real dx_ = 0;
  Quotient by_dx_, by_step_, by_dz_;
  std::vector<real> length_edges_, height_edges_;
  real inv_log_length_ = 0, inv_log_height_ = 0;
  // Per grain. Levels 0 .. below_ - 1 are under the grain: each is either in an open hop (its
  // take-off x is not NaN) or was under the grain when the diagnostics started. The rows of x_up_
  // and seg_ (levels entries per grain) hold meaningful values only there, at k < below_; the rest
  // is never read before it is written (a take-off writes it).
  // The apex of the hop at level k is the highest centre since the grain last crossed k upward.
  // Those crossings are in the order of the levels (to cross k + 1 upward the grain must be above
  // k), so the apexes are maxima over nested windows of samples: the window of level k is the
  // samples from its crossing to that of k + 1 (its "segment") followed by the window of k + 1.
  // Only the segment maxima are stored, seg_ for k < below_ - 1 and top_ for the highest level
  // under the grain, whose segment is still growing; the apex at level k is the max of the
  // segments of k .. below_ - 1. A sample that crosses no level touches top_ only (nothing at all
  // for a grain below every level); a crossing touches the levels it crosses. Exact: the max of
  // the same heights as one running max per level (sign of a zero aside, which no output sees).
  std::vector<real> x_prev_, x_unwrapped_;
  std::vector<std::uint32_t> below_;  // levels at or below the grain at the last sample
  std::vector<real> x_up_, seg_;      // per grain and level: take-off x (NaN: none seen), segment max (NaN: empty)
  std::vector<real> top_;             // per grain: the segment max of level below_ - 1
  std::vector<real> scratch_;         // for reorder
  std::vector<real> scratch_rows_;    // for reorder: the rows of x_up_ and seg_
  std::vector<std::uint32_t> scratch_u32_;
  // The block sums by name (checkpoint, reset), const or not with *this.
  template <class Self>
  static auto sums(Self& d) {
    return std::array{std::pair{"phi", &d.phi_},     std::pair{"flux", &d.flux_},   std::pair{"vf", &d.vf_},
                      std::pair{"coll", &d.coll_},   std::pair{"psi", &d.psi_},     std::pair{"hop_h", &d.hop_h_},
                      std::pair{"short", &d.short_}, std::pair{"ero", &d.ero_},     std::pair{"dep", &d.dep_},
                      std::pair{"hop_flux", &d.hop_flux_}, std::pair{"hops", &d.hops_},
                      std::pair{"x_ero", &d.xero_},     std::pair{"x_dep", &d.xdep_},   std::pair{"x_hop_flux", &d.xhflux_},
                      std::pair{"x_below", &d.xbelow_}, std::pair{"x_vol", &d.xvol_}};
  }
  // Block sums.
  real duration_ = 0, q_sum_ = 0;
  // The volume fraction's samples: the time since the last one (its weight at the next), the sum
  // of the weights in this block, the samples since the last one.
  real vf_pending_ = 0, vf_time_ = 0;
  std::size_t vf_phase_ = 0;
  std::size_t samples_ = 0;
  std::vector<real> phi_, flux_, vf_, vf_tmp_, coll_, psi_, hop_h_, short_, ero_, dep_, hop_flux_, hops_;
  // Along x: xbelow_ is by the number of levels at or below the grain ((levels + 1) x Nx), summed
  // into flux_below per level by take_block; xvol_ is sum V dt per bin, fixed grains included, by
  // the same index ((levels + 1) x Nx).
  std::vector<real> xero_, xdep_, xhflux_, xbelow_, xvol_;
};

}  // namespace ripples
