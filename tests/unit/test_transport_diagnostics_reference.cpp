// TransportDiagnostics (analysis/transport_diagnostics) against a straightforward reference: the
// implementation that keeps one take-off x and one running apex per grain and level and updates
// every level under every grain at every sample (the code before the segment maxima). Both are
// driven through the same random trajectories (hops over one or many levels at once, heights
// exactly on a level, periodic wrapping, long steps, fixed grains), re-orderings and checkpoints
// (each one's own, and each loading the other's: the format is the same), and every block and
// every sample's q_s must be the same bit for bit.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <numbers>
#include <numeric>
#include <random>
#include <string>
#include <unistd.h>
#include <vector>

#include "ripples/analysis/bed_profile.hpp"
#include "ripples/analysis/transport_diagnostics.hpp"
#include "ripples/core/box.hpp"
#include "ripples/io/checkpoint.hpp"

using namespace ripples;

namespace {

constexpr real kNaN = std::numeric_limits<real>::quiet_NaN();

// The reference: per grain and level, x_up (NaN: no hop) and apex, every level under the grain
// updated at every sample. Same sums, same take_block, same checkpoint keys.
class Reference {
  // The block sums by name (declared first: the members below use its deduced type).
  template <class Self>
  static auto sums(Self& d) {
    return std::array{std::pair{"phi", &d.phi_},     std::pair{"flux", &d.flux_},   std::pair{"vf", &d.vf_},
                      std::pair{"coll", &d.coll_},   std::pair{"psi", &d.psi_},     std::pair{"hop_h", &d.hop_h_},
                      std::pair{"short", &d.short_}, std::pair{"ero", &d.ero_},     std::pair{"dep", &d.dep_},
                      std::pair{"hop_flux", &d.hop_flux_}, std::pair{"hops", &d.hops_},
                      std::pair{"x_ero", &d.xero_},     std::pair{"x_dep", &d.xdep_},   std::pair{"x_hop_flux", &d.xhflux_},
                      std::pair{"x_below", &d.xbelow_}, std::pair{"x_vol", &d.xvol_}};
  }

 public:
  Reference(const TransportDiagnosticsParams& p, const Grains& g) : p_(p) {
    nz_ = static_cast<std::size_t>(std::ceil(p.z_max / p.dz));
    nx_ = std::max<std::size_t>(1, static_cast<std::size_t>(std::llround(p.lx / p.x_bin)));
    dx_ = p.lx / static_cast<real>(nx_);
    length_edges_ = log_bin_edges(p.length_min, p.length_max, p.length_bins);
    height_edges_ = log_bin_edges(p.height_min, p.height_max, p.height_bins);
    inv_log_length_ = static_cast<real>(p.length_bins) / std::log(p.length_max / p.length_min);
    inv_log_height_ = static_cast<real>(p.height_bins) / std::log(p.height_max / p.height_min);
    const std::size_t n = g.size(), L = p.levels;
    x_prev_ = g.x;
    x_unwrapped_ = g.x;
    below_.resize(n);
    for (std::size_t i = 0; i < n; ++i) below_[i] = levels_below(g.z[i]);
    x_up_.assign(n * L, kNaN);
    apex_.assign(n * L, kNaN);
    phi_.assign(nz_, 0), flux_.assign(nz_, 0), vf_.assign(nz_, 0), coll_.assign(nz_, 0);
    psi_.assign(L * p.length_bins, 0), hop_h_.assign(L * p.height_bins, 0), short_.assign(L, 0);
    ero_.assign(L * 2, 0), dep_.assign(L * 2, 0), hop_flux_.assign(L * 2, 0), hops_.assign(L, 0);
    xero_.assign(L * 2 * nx_, 0), xdep_.assign(L * 2 * nx_, 0), xhflux_.assign(L * 2 * nx_, 0);
    xbelow_.assign((L + 1) * nx_, 0), xvol_.assign((L + 1) * nx_, 0);
  }

  real sample(const Grains& g, real dt) {
    const std::size_t n = g.size(), L = p_.levels;
    const real inv_dz = 1 / p_.dz;
    real q = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const real vol = volume_of(g.radius[i]);
      const std::size_t xb = x_bin_of(g.x[i]);
      if (g.fixed[i]) {
        xvol_[levels_below(g.z[i]) * nx_ + xb] += vol * dt;
        continue;
      }
      const real zb = std::floor(g.z[i] * inv_dz);
      if (zb >= 0 && zb < static_cast<real>(nz_)) {
        const auto b = static_cast<std::size_t>(zb);
        phi_[b] += vol * std::fmax(g.vz[i], 0) * dt;
        flux_[b] += vol * g.vx[i] * dt;
      }
      q += vol * g.vx[i];
      x_unwrapped_[i] += min_image(g.x[i] - x_prev_[i], p_.lx);
      x_prev_[i] = g.x[i];
      const real xu = x_unwrapped_[i], z = g.z[i];
      const std::size_t before = below_[i], now = levels_below(z);
      if (now > before) {
        for (std::size_t k = before; k < now; ++k) x_up_[i * L + k] = xu, apex_[i * L + k] = z;
      } else if (now < before) {
        for (std::size_t k = now; k < before; ++k) land(i, k, vol, xu);
      }
      for (std::size_t k = 0; k < now; ++k) apex_[i * L + k] = std::fmax(apex_[i * L + k], z);
      below_[i] = now;
      xbelow_[now * nx_ + xb] += vol * g.vx[i] * dt;
      xvol_[now * nx_ + xb] += vol * dt;
    }
    // The volume fraction at every volume_every-th sample, weighted by the time since the last.
    vf_wait_ += dt;
    if (++vf_count_ == p_.volume_every) {
      std::vector<real> vf(nz_, 0);
      accumulate_volume_fraction(g, p_.lx, p_.dz, true, [&](std::size_t i) { return g.z[i]; }, vf);
      for (std::size_t b = 0; b < nz_; ++b) vf_[b] += vf[b] * vf_wait_;
      vf_weight_ += vf_wait_;
      vf_wait_ = 0;
      vf_count_ = 0;
    }
    q /= p_.phi_b * p_.lx;
    q_sum_ += q * dt;
    duration_ += dt;
    ++samples_;
    return q;
  }

  void add_collisions(std::span<const real> heights) {
    const real inv_dz = 1 / p_.dz;
    for (real z : heights) {
      const real zb = std::floor(z * inv_dz);
      if (zb >= 0 && zb < static_cast<real>(nz_)) coll_[static_cast<std::size_t>(zb)] += 1;
    }
  }

  void reorder(std::span<const std::uint32_t> order) {
    const std::size_t n = x_prev_.size(), L = p_.levels;
    auto by_grain = [&](auto& v, std::size_t width) {
      auto old = v;
      for (std::size_t k = 0; k < n; ++k)
        for (std::size_t j = 0; j < width; ++j) v[k * width + j] = old[order[k] * width + j];
    };
    by_grain(x_prev_, 1), by_grain(x_unwrapped_, 1), by_grain(below_, 1), by_grain(x_up_, L), by_grain(apex_, L);
  }

  DiagnosticsBlock take_block() {
    DiagnosticsBlock b;
    b.duration = duration_;
    b.samples = samples_;
    const real T = duration_ > 0 ? duration_ : kNaN;
    const real area = p_.lx * 1;
    const real prof = 1 / (p_.phi_b * area * p_.dz * T);
    b.q_s = q_sum_ / T;
    b.phi.resize(nz_), b.flux.resize(nz_), b.volume_fraction.resize(nz_), b.collisions.resize(nz_);
    for (std::size_t k = 0; k < nz_; ++k) {
      b.phi[k] = phi_[k] * prof;
      b.flux[k] = flux_[k] * prof;
      b.volume_fraction[k] = vf_[k] / (vf_weight_ > 0 ? vf_weight_ : std::nan(""));
      b.collisions[k] = coll_[k] / (area * p_.dz * T);
    }
    const real rate = 1 / (p_.phi_b * area * T);
    const std::size_t L = p_.levels;
    b.psi.resize(psi_.size());
    for (std::size_t k = 0; k < L; ++k)
      for (std::size_t j = 0; j < p_.length_bins; ++j)
        b.psi[k * p_.length_bins + j] = psi_[k * p_.length_bins + j] * rate / (length_edges_[j + 1] - length_edges_[j]);
    b.hop_height.resize(hop_h_.size());
    for (std::size_t k = 0; k < L; ++k)
      for (std::size_t j = 0; j < p_.height_bins; ++j)
        b.hop_height[k * p_.height_bins + j] =
            hop_h_[k * p_.height_bins + j] * rate / (height_edges_[j + 1] - height_edges_[j]);
    auto scaled = [&](const std::vector<real>& v) {
      std::vector<real> r(v.size());
      for (std::size_t j = 0; j < v.size(); ++j) r[j] = v[j] * rate;
      return r;
    };
    b.short_hops = scaled(short_), b.erosion = scaled(ero_), b.deposition = scaled(dep_);
    b.hop_flux = scaled(hop_flux_);
    b.hops = hops_;
    const real per_bin = 1 / (p_.phi_b * 1 * dx_ * T), per_width = 1 / (p_.phi_b * 1 * T);
    b.x_erosion.resize(xero_.size()), b.x_deposition.resize(xdep_.size()), b.x_hop_flux.resize(xhflux_.size());
    for (std::size_t j = 0; j < xero_.size(); ++j) {
      b.x_erosion[j] = xero_[j] * per_bin;
      b.x_deposition[j] = xdep_[j] * per_bin;
      b.x_hop_flux[j] = xhflux_[j] * per_width;
    }
    b.x_flux_below.assign(L * nx_, 0);
    b.x_flux.assign(nx_, 0);
    for (std::size_t j = 0; j < nx_; ++j) {
      real below = 0;
      for (std::size_t k = 0; k < L; ++k) {
        below += xbelow_[k * nx_ + j];
        b.x_flux_below[k * nx_ + j] = below * per_bin;
      }
      b.x_flux[j] = (below + xbelow_[L * nx_ + j]) * per_bin;
    }
    b.x_bed_below.assign(L * nx_, 0);
    b.x_bed.assign(nx_, 0);
    std::vector<real> cum(nx_, 0);
    for (std::size_t k = 0; k <= L; ++k) {
      real tot = 0;
      for (std::size_t j = 0; j < nx_; ++j) cum[j] += xvol_[k * nx_ + j], tot += cum[j];
      real* out = k < L ? b.x_bed_below.data() + k * nx_ : b.x_bed.data();
      for (std::size_t j = 0; j < nx_; ++j) out[j] = (cum[j] / (dx_ * 1) - tot / (p_.lx * 1)) / (p_.phi_b * T);
    }
    duration_ = q_sum_ = 0;
    vf_weight_ = 0;
    samples_ = 0;
    for (const auto& [name, v] : sums(*this)) std::fill(v->begin(), v->end(), 0);
    return b;
  }

  void save_state(StateOut& s) const {
    s.put("x_prev", std::span<const real>(x_prev_));
    s.put("x_unwrapped", std::span<const real>(x_unwrapped_));
    s.put("below", std::span<const std::uint64_t>(below_));
    s.put("x_up", std::span<const real>(x_up_));
    s.put("apex", std::span<const real>(apex_));
    s.put("duration", duration_);
    s.put("q_sum", q_sum_);
    s.put("samples", static_cast<std::uint64_t>(samples_));
    s.put("volume_pending", vf_wait_);
    s.put("volume_time", vf_weight_);
    s.put("volume_phase", static_cast<std::uint64_t>(vf_count_));
    for (const auto& [name, v] : sums(*this)) s.put(name, std::span<const real>(*v));
  }

  void load_state(const StateIn& s) {
    const std::size_t n = x_prev_.size(), nl = x_up_.size();
    s.get("x_prev", x_prev_, n);
    s.get("x_unwrapped", x_unwrapped_, n);
    s.get("below", below_, n);
    s.get("x_up", x_up_, nl);
    s.get("apex", apex_, nl);
    duration_ = s.get_real("duration");
    q_sum_ = s.get_real("q_sum");
    samples_ = static_cast<std::size_t>(s.get_uint("samples"));
    vf_wait_ = s.get_real("volume_pending");
    vf_weight_ = s.get_real("volume_time");
    vf_count_ = static_cast<std::size_t>(s.get_uint("volume_phase"));
    for (const auto& [name, v] : sums(*this)) s.get(name, *v, v->size());
  }

 private:
  static real volume_of(real radius) { return real(4) / 3 * std::numbers::pi_v<real> * radius * radius * radius; }
  real wrap_x(real x) const {
    const real w = x - p_.lx * std::floor(x / p_.lx);
    return w >= p_.lx || w < 0 ? 0 : w;
  }
  std::size_t x_bin_of(real x) const { return std::min(static_cast<std::size_t>(wrap_x(x) / dx_), nx_ - 1); }
  std::size_t levels_below(real z) const {
    const real k = std::floor((z - p_.level_min) / p_.level_step) + 1;
    if (!(k > 0)) return 0;
    return k >= static_cast<real>(p_.levels) ? p_.levels : static_cast<std::size_t>(k);
  }
  static std::size_t log_bin(real v, real lo, real inv_log_step, std::size_t bins) {
    const real b = std::floor(std::log(v / lo) * inv_log_step);
    if (!(b >= 0)) return 0;
    return b >= static_cast<real>(bins) ? bins - 1 : static_cast<std::size_t>(b);
  }
  void add_segment(real a, real b, real w, real* out) const {
    if (b < a) std::swap(a, b), w = -w;
    real r = b - a;
    const real windings = std::floor(r / p_.lx);
    if (windings > 0) {
      for (std::size_t j = 0; j < nx_; ++j) out[j] += w * windings;
      r -= windings * p_.lx;
    }
    const real s = wrap_x(a);
    std::size_t j = x_bin_of(s);
    real piece = std::min(r, static_cast<real>(j + 1) * dx_ - s);
    while (r > 0) {
      piece = std::fmax(piece, 0);
      out[j] += w * piece / dx_;
      r -= piece;
      j = j + 1 == nx_ ? 0 : j + 1;
      piece = std::min(r, dx_);
    }
  }
  void land(std::size_t i, std::size_t k, real volume, real xu) {
    const std::size_t L = p_.levels;
    const real x_up = x_up_[i * L + k];
    x_up_[i * L + k] = kNaN;
    if (x_up != x_up) return;
    const real l = xu - x_up, h = apex_[i * L + k] - p_.level(k);
    const std::size_t pop = h < p_.reptation_height ? kReptation : kSaltation;
    ero_[k * 2 + pop] += volume;
    dep_[k * 2 + pop] += volume;
    hop_flux_[k * 2 + pop] += volume * l;
    const std::size_t row = (k * 2 + pop) * nx_;
    xero_[row + x_bin_of(x_up)] += volume;
    xdep_[row + x_bin_of(xu)] += volume;
    add_segment(x_up, xu, volume, xhflux_.data() + row);
    hops_[k] += 1;
    if (l >= p_.length_min)
      psi_[k * p_.length_bins + log_bin(std::min(l, p_.length_max * real(0.999999)), p_.length_min, inv_log_length_,
                                        p_.length_bins)] += volume;
    else
      short_[k] += volume;
    if (h >= p_.height_min)
      hop_h_[k * p_.height_bins + log_bin(h, p_.height_min, inv_log_height_, p_.height_bins)] += volume;
  }

  TransportDiagnosticsParams p_;
  std::size_t nz_ = 0, nx_ = 1;
  real dx_ = 0;
  std::vector<real> length_edges_, height_edges_;
  real inv_log_length_ = 0, inv_log_height_ = 0;
  std::vector<real> x_prev_, x_unwrapped_;
  std::vector<std::uint64_t> below_;
  std::vector<real> x_up_, apex_;
  real duration_ = 0, q_sum_ = 0;
  std::size_t samples_ = 0;
  real vf_wait_ = 0, vf_weight_ = 0;
  std::size_t vf_count_ = 0;
  std::vector<real> phi_, flux_, vf_, coll_, psi_, hop_h_, short_, ero_, dep_, hop_flux_, hops_;
  std::vector<real> xero_, xdep_, xhflux_, xbelow_, xvol_;
};

bool same_bits(real a, real b) { return std::memcmp(&a, &b, sizeof(real)) == 0; }

// Every field of two blocks, bit for bit; names the first differing entry.
void expect_same(const DiagnosticsBlock& a, const DiagnosticsBlock& b, const std::string& where) {
  EXPECT_TRUE(same_bits(a.duration, b.duration)) << where;
  EXPECT_EQ(a.samples, b.samples) << where;
  EXPECT_TRUE(same_bits(a.q_s, b.q_s)) << where << ": q_s " << a.q_s << " vs " << b.q_s;
  const std::array<std::pair<const char*, std::pair<const std::vector<real>*, const std::vector<real>*>>, 18> fields{{
      {"phi", {&a.phi, &b.phi}},
      {"flux", {&a.flux, &b.flux}},
      {"volume_fraction", {&a.volume_fraction, &b.volume_fraction}},
      {"collisions", {&a.collisions, &b.collisions}},
      {"psi", {&a.psi, &b.psi}},
      {"hop_height", {&a.hop_height, &b.hop_height}},
      {"short_hops", {&a.short_hops, &b.short_hops}},
      {"erosion", {&a.erosion, &b.erosion}},
      {"deposition", {&a.deposition, &b.deposition}},
      {"hop_flux", {&a.hop_flux, &b.hop_flux}},
      {"hops", {&a.hops, &b.hops}},
      {"x_erosion", {&a.x_erosion, &b.x_erosion}},
      {"x_deposition", {&a.x_deposition, &b.x_deposition}},
      {"x_hop_flux", {&a.x_hop_flux, &b.x_hop_flux}},
      {"x_flux_below", {&a.x_flux_below, &b.x_flux_below}},
      {"x_flux", {&a.x_flux, &b.x_flux}},
      {"x_bed", {&a.x_bed, &b.x_bed}},
      {"x_bed_below", {&a.x_bed_below, &b.x_bed_below}},
  }};
  for (const auto& [name, v] : fields) {
    ASSERT_EQ(v.first->size(), v.second->size()) << where << ": " << name;
    for (std::size_t j = 0; j < v.first->size(); ++j)
      if (!same_bits((*v.first)[j], (*v.second)[j])) {
        ADD_FAILURE() << where << ": " << name << "[" << j << "] " << (*v.first)[j] << " vs " << (*v.second)[j];
        break;
      }
  }
}

std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("ripples_diag_ref_" + std::to_string(::getpid()) + "_" + name))
      .string();
}

// Saves a (anything with save_state) into a checkpoint file and loads it into b.
template <class A, class B>
void round_trip(const A& a, B& b, const std::string& name) {
  const std::string path = temp_path(name);
  {
    CheckpointWriter w(path);
    StateOut root = w.root();
    StateOut s = root.group("diagnostics");
    a.save_state(s);
    w.commit();
  }
  {
    const CheckpointReader r(path);
    b.load_state(r.root().group("diagnostics"));
  }
  std::filesystem::remove(path);
}

struct Case {
  TransportDiagnosticsParams p;
  std::size_t grains = 0, fixed = 0;
  unsigned seed = 1;
  int samples = 0;
};

// Random trajectories: each grain's height is a random walk with jumps of many levels either way
// now and then, a height exactly on a level, flights above every level and dives below all of
// them; x moves by small steps either way (wrapped into [0, L_x) as the integrator does) and
// now and then by a long one (past L_x / 2: the unwrapping takes the other image, the same in
// both). Blocks are taken, the grains re-ordered and the state checkpointed at random samples.
void run_case(const Case& c) {
  const TransportDiagnosticsParams& p = c.p;
  std::mt19937_64 rng(c.seed);
  std::uniform_real_distribution<real> u01(0, 1);
  const real top = p.level(p.levels - 1);
  Grains g;
  for (std::size_t i = 0; i < c.grains; ++i) {
    const real dia = 0.8 + 0.4 * u01(rng);
    g.add(dia, p.lx * u01(rng), p.level_min - 2 + (top - p.level_min + 4) * u01(rng), 0, 0, 0, i < c.fixed);
  }
  TransportDiagnostics diag(p, g);
  Reference ref(p, g);
  Grains::Scratch scratch;
  std::vector<real> heights;
  int blocks = 0, reorders = 0, checkpoints = 0;
  real hops = 0;
  std::array<int, 2> populations{};
  for (int s = 1; s <= c.samples; ++s) {
    for (std::size_t i = c.fixed; i < c.grains; ++i) {
      const real r = u01(rng);
      real z = g.z[i];
      if (r < 0.03) z += (u01(rng) - 0.5) * 6 * (top - p.level_min);             // many levels at once
      else if (r < 0.05) z = p.level(static_cast<std::size_t>(u01(rng) * p.levels));  // exactly on a level
      else if (r < 0.06) z = top + 1 + 5 * u01(rng);                             // above every level
      else if (r < 0.07) z = p.level_min - 1 - u01(rng);                         // below every level
      else z += (u01(rng) - 0.5) * 0.8 * p.level_step;                           // a level now and then
      z = std::clamp<real>(z, p.level_min - 5, top + 10);
      real x = g.x[i] + (u01(rng) < 0.02 ? (u01(rng) - 0.5) * 1.6 * p.lx : (u01(rng) - 0.4) * 3);
      x -= p.lx * std::floor(x / p.lx);
      if (!(x < p.lx)) x = 0;
      g.vx[i] = (g.x[i] == x ? 0 : (u01(rng) - 0.3) * 4);
      g.vz[i] = u01(rng) < 0.1 ? -0.0 : z - g.z[i];
      g.x[i] = x, g.z[i] = z;
    }
    const real dt = s % 7 == 0 ? real(0.013) : real(0.004);
    const real qa = diag.sample(g, dt), qb = ref.sample(g, dt);
    ASSERT_TRUE(same_bits(qa, qb)) << "sample " << s << ": q " << qa << " vs " << qb;
    if (u01(rng) < 0.3) {
      heights.clear();
      for (int k = 0; k < 5; ++k) heights.push_back((top + 3) * u01(rng));
      diag.add_collisions(heights), ref.add_collisions(heights);
    }
    const real e = u01(rng);
    if (e < 0.04) {
      const DiagnosticsBlock b = ref.take_block();
      expect_same(diag.take_block(), b, "block at sample " + std::to_string(s));
      if (::testing::Test::HasFailure()) return;
      for (std::size_t k = 0; k < p.levels; ++k) {
        hops += b.hops[k];
        populations[kReptation] += b.deposition[k * 2 + kReptation] > 0;
        populations[kSaltation] += b.deposition[k * 2 + kSaltation] > 0;
      }
      ++blocks;
    } else if (e < 0.08) {
      std::vector<std::uint32_t> order(c.grains);
      std::iota(order.begin(), order.end(), 0u);
      std::shuffle(order.begin(), order.end(), rng);
      g.reorder(order, scratch);
      diag.reorder(order), ref.reorder(order);
      ++reorders;
    } else if (e < 0.10) {
      // Each restarts from a checkpoint: its own, or (every other time) the other's.
      const std::string tag = std::to_string(c.seed) + "_" + std::to_string(s);
      TransportDiagnostics d2(p, g);
      Reference r2(p, g);
      if (checkpoints % 2 == 0) {
        round_trip(diag, d2, tag + "_a");
        round_trip(ref, r2, tag + "_b");
      } else {
        round_trip(ref, d2, tag + "_c");
        round_trip(diag, r2, tag + "_d");
      }
      diag = d2, ref = r2;
      ++checkpoints;
    }
  }
  expect_same(diag.take_block(), ref.take_block(), "last block");
  EXPECT_GT(blocks, 3);
  EXPECT_GT(reorders, 3);
  EXPECT_GT(checkpoints, 3);
  EXPECT_GT(hops, 10 * static_cast<real>(c.grains));  // plenty of hops, of both kinds
  EXPECT_GT(populations[kReptation], 0);
  if (p.level(p.levels - 1) - p.level_min > p.reptation_height) EXPECT_GT(populations[kSaltation], 0);
}

TransportDiagnosticsParams base_params() {
  TransportDiagnosticsParams p;
  p.lx = 37.3;
  p.phi_b = 0.6;
  p.dz = 0.25;
  p.z_max = 20;
  p.level_min = 1.5;
  p.level_step = 0.5;
  p.levels = 21;
  p.reptation_height = 3;
  p.x_bin = 2;
  return p;
}

}  // namespace

TEST(TransportDiagnosticsReference, RandomTrajectoriesGiveTheSameBlocksBitForBit) {
  Case c;
  c.p = base_params();
  c.grains = 300, c.fixed = 20, c.seed = 7, c.samples = 1500;
  run_case(c);
}

TEST(TransportDiagnosticsReference, UnevenLevelsAndBinsGiveTheSameBlocksBitForBit) {
  // Steps and bins that are no powers of two, levels reaching below z = 0, one bin along x.
  Case c;
  c.p = base_params();
  c.p.lx = 11.7, c.p.x_bin = 20, c.p.dz = 0.3, c.p.level_min = -0.7, c.p.level_step = 0.37, c.p.levels = 33;
  c.p.reptation_height = 1.1;
  c.grains = 200, c.fixed = 5, c.seed = 11, c.samples = 1500;
  run_case(c);
}

TEST(TransportDiagnosticsReference, VolumeFractionEveryFifthSampleGivesTheSameBlocksBitForBit) {
  Case c;
  c.p = base_params();
  c.p.volume_every = 5;
  c.grains = 300, c.fixed = 20, c.seed = 8, c.samples = 1500;
  run_case(c);
}

TEST(TransportDiagnosticsReference, OneLevelGivesTheSameBlocksBitForBit) {
  Case c;
  c.p = base_params();
  c.p.levels = 1, c.p.level_min = 3;
  c.grains = 100, c.fixed = 0, c.seed = 3, c.samples = 1500;
  run_case(c);
}

TEST(TransportDiagnosticsReference, CheckpointWithTooManyLevelsUnderAGrainIsRefused) {
  const TransportDiagnosticsParams p = base_params();
  Grains g;
  g.add(1, 3, 2), g.add(1, 5, 40);
  TransportDiagnostics d(p, g);
  // "below" says that grain 1 has more levels under it than there are.
  const std::string path = temp_path("bad_below");
  {
    CheckpointWriter w(path);
    StateOut root = w.root();
    StateOut s = root.group("diagnostics");
    s.put("x_prev", std::span<const real>(g.x));
    s.put("x_unwrapped", std::span<const real>(g.x));
    const std::vector<std::uint64_t> below{0, p.levels + 1};
    s.put("below", std::span<const std::uint64_t>(below));
    w.commit();
  }
  try {
    const CheckpointReader r(path);
    d.load_state(r.root().group("diagnostics"));
    ADD_FAILURE() << "a grain with more levels under it than there are was accepted";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("below"), std::string::npos) << e.what();
  }
  std::filesystem::remove(path);
}
