#include "ripples/analysis/transport_diagnostics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

#include <fmt/format.h>

#include "ripples/core/box.hpp"
#include "ripples/io/checkpoint.hpp"
#include "ripples/physics/sphere_slab.hpp"

namespace ripples {

namespace {
constexpr real kNaN = std::numeric_limits<real>::quiet_NaN();
real volume_of(real radius) { return real(4) / 3 * std::numbers::pi_v<real> * radius * radius * radius; }
// std::fmax without its call (glibc's is not inlined): the larger of the two, the other one where
// one is NaN. The same value as std::fmax, up to the sign of a zero.
inline real max_of(real a, real b) { return a > b || b != b ? a : b; }
// static_cast<std::ptrdiff_t>(std::floor(x)), without floor's call where |x| < 2^52.
inline std::ptrdiff_t floor_index(real x) {
  if (std::fabs(x) < real(0x1p52)) {
    const auto t = static_cast<std::ptrdiff_t>(x);  // towards zero
    return static_cast<real>(t) > x ? t - 1 : t;
  }
  return static_cast<std::ptrdiff_t>(std::floor(x));
}
}  // namespace

std::vector<real> log_bin_edges(real lo, real hi, std::size_t bins) {
  if (!(lo > 0 && hi > lo) || bins == 0) throw std::invalid_argument("log_bin_edges: need 0 < lo < hi and bins >= 1");
  std::vector<real> e(bins + 1);
  for (std::size_t k = 0; k <= bins; ++k)
    e[k] = lo * std::pow(hi / lo, static_cast<real>(k) / static_cast<real>(bins));
  return e;
}

std::complex<real> project_mode(std::span<const real> f, real length, std::size_t m) {
  const std::size_t n = f.size();
  if (n == 0 || !(length > 0)) throw std::invalid_argument("project_mode: needs a profile and a length > 0");
  const real k = 2 * std::numbers::pi_v<real> * static_cast<real>(m) / length, dx = length / static_cast<real>(n);
  real re = 0, im = 0;
  for (std::size_t j = 0; j < n; ++j) {
    const real a = k * (static_cast<real>(j) + real(0.5)) * dx;
    re += f[j] * std::cos(a);
    im -= f[j] * std::sin(a);
  }
  return {2 * re / static_cast<real>(n), 2 * im / static_cast<real>(n)};
}

TransportDiagnostics::Quotient::Quotient(real divisor) : d(divisor), inv(1 / divisor) {
  int e = 0;
  product = std::isnormal(d) && std::isnormal(inv) && std::frexp(d, &e) == real(0.5);
}

TransportDiagnostics::TransportDiagnostics(const TransportDiagnosticsParams& p, const Grains& g) : p_(p) {
  if (!(p.lx > 0 && p.phi_b > 0 && p.dz > 0 && p.z_max > 0 && p.level_step > 0 && p.levels >= 1 && p.x_bin > 0))
    throw std::invalid_argument("TransportDiagnostics: lx, phi_b, dz, z_max, level_step, x_bin must be > 0, levels >= 1");
  nz_ = static_cast<std::size_t>(std::ceil(p.z_max / p.dz));
  if (!(p.lx / p.x_bin <= 1e5)) throw std::invalid_argument("TransportDiagnostics: more than 1e5 bins along x (x_bin)");
  nx_ = std::max<std::size_t>(1, static_cast<std::size_t>(std::llround(p.lx / p.x_bin)));
  dx_ = p.lx / static_cast<real>(nx_);
  by_dx_ = Quotient(dx_);
  by_step_ = Quotient(p.level_step);
  by_dz_ = Quotient(p.dz);
  length_edges_ = log_bin_edges(p.length_min, p.length_max, p.length_bins);
  height_edges_ = log_bin_edges(p.height_min, p.height_max, p.height_bins);
  inv_log_length_ = static_cast<real>(p.length_bins) / std::log(p.length_max / p.length_min);
  inv_log_height_ = static_cast<real>(p.height_bins) / std::log(p.height_max / p.height_min);
  const std::size_t n = g.size(), L = p.levels;
  x_prev_ = g.x;
  x_unwrapped_ = g.x;
  below_.resize(n);
  for (std::size_t i = 0; i < n; ++i) below_[i] = static_cast<std::uint32_t>(levels_below(g.z[i]));
  // Grains already above a level at the start are in no hop we saw begin.
  x_up_.assign(n * L, kNaN);
  seg_.assign(n * L, kNaN);
  top_.assign(n, kNaN);
  phi_.assign(nz_, 0);
  flux_.assign(nz_, 0);
  vf_.assign(nz_, 0);
  vf_tmp_.assign(nz_, 0);
  coll_.assign(nz_, 0);
  psi_.assign(L * p.length_bins, 0);
  hop_h_.assign(L * p.height_bins, 0);
  short_.assign(L, 0);
  ero_.assign(L * 2, 0);
  dep_.assign(L * 2, 0);
  hop_flux_.assign(L * 2, 0);
  hops_.assign(L, 0);
  xero_.assign(L * 2 * nx_, 0);
  xdep_.assign(L * 2 * nx_, 0);
  xhflux_.assign(L * 2 * nx_, 0);
  xbelow_.assign((L + 1) * nx_, 0);
  xvol_.assign((L + 1) * nx_, 0);
}

real TransportDiagnostics::wrap_x(real x) const {
  if (x > 0 && x < p_.lx) return x;  // (x / lx < 1 there, floor 0: the same as below)
  const real w = x - p_.lx * std::floor(x / p_.lx);
  return w >= p_.lx || w < 0 ? 0 : w;
}

std::size_t TransportDiagnostics::x_bin_of(real x) const {
  return std::min(static_cast<std::size_t>(by_dx_.of(wrap_x(x))), nx_ - 1);
}

void TransportDiagnostics::add_segment(real a, real b, real w, real* out) const {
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
    out[j] += by_dx_.of(w * piece);
    r -= piece;
    j = j + 1 == nx_ ? 0 : j + 1;
    piece = std::min(r, dx_);
  }
}

std::size_t TransportDiagnostics::levels_below(real z) const {
  const real k = std::floor(by_step_.of(z - p_.level_min)) + 1;
  if (!(k > 0)) return 0;
  return k >= static_cast<real>(p_.levels) ? p_.levels : static_cast<std::size_t>(k);
}

std::size_t TransportDiagnostics::log_bin(real v, real lo, real inv_log_step, std::size_t bins) {
  const real b = std::floor(std::log(v / lo) * inv_log_step);
  if (!(b >= 0)) return 0;
  return b >= static_cast<real>(bins) ? bins - 1 : static_cast<std::size_t>(b);
}

void TransportDiagnostics::land(std::size_t i, std::size_t k, real volume, real xu, real apex) {
  const real x_up = x_up_[i * p_.levels + k];
  if (x_up != x_up) return;  // no take-off seen
  const real l = xu - x_up, h = apex - p_.level(k);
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
  if (h >= p_.height_min) hop_h_[k * p_.height_bins + log_bin(h, p_.height_min, inv_log_height_, p_.height_bins)] += volume;
}

real TransportDiagnostics::sample(const Grains& g, real dt) {
  const std::size_t n = g.size(), L = p_.levels;
  if (n != x_prev_.size()) throw std::invalid_argument("TransportDiagnostics::sample: the number of grains changed");
  const real inv_dz = 1 / p_.dz;
  const auto nbins = static_cast<std::ptrdiff_t>(nz_);
  vf_pending_ += dt;
  const bool volume = ++vf_phase_ >= p_.volume_every;
  if (volume) std::fill(vf_tmp_.begin(), vf_tmp_.end(), 0);
  real q = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const real vol = volume_of(g.radius[i]);
    const std::size_t xb = x_bin_of(g.x[i]);
    if (volume) {  // The volume fraction, fixed grains too, as accumulate_volume_fraction (analysis/bed_profile.hpp) sums it
      const real zc = g.z[i], r = g.radius[i];
      const std::ptrdiff_t k0 = floor_index(by_dz_.of(zc - r)), k1 = floor_index(by_dz_.of(zc + r));
      for (std::ptrdiff_t k = k0 > 0 ? k0 : 0; k <= k1 && k < nbins; ++k)
        vf_tmp_[k] += sphere_slab_volume(zc, r, k * p_.dz, (k + 1) * p_.dz);
    }
    if (g.fixed[i]) {
      xvol_[levels_below(g.z[i]) * nx_ + xb] += vol * dt;
      continue;
    }
    // Profiles, by the centre's bin, weighted by the time this sample stands for.
    const real zb = std::floor(g.z[i] * inv_dz);
    if (zb >= 0 && zb < static_cast<real>(nz_)) {
      const auto b = static_cast<std::size_t>(zb);
      phi_[b] += vol * max_of(g.vz[i], 0) * dt;
      flux_[b] += vol * g.vx[i] * dt;
    }
    q += vol * g.vx[i];
    // Hops: the levels crossed since the last sample.
    x_unwrapped_[i] += min_image(g.x[i] - x_prev_[i], p_.lx);
    x_prev_[i] = g.x[i];
    const real xu = x_unwrapped_[i], z = g.z[i];
    const std::size_t before = below_[i], now = levels_below(z);
    if (now == before) {  // no crossing: z joins the windows of all the levels under the grain
      if (now > 0) top_[i] = max_of(top_[i], z);
    } else {
      real* const x_up = x_up_.data() + i * L;
      real* const seg = seg_.data() + i * L;
      if (now > before) {  // take-offs at before .. now - 1: the lower ones' segments are empty
        if (before > 0) seg[before - 1] = top_[i];
        for (std::size_t k = before; k < now; ++k) x_up[k] = xu, seg[k] = kNaN;
        top_[i] = z;
      } else {  // landings at now .. before - 1, from the top down (the levels' sums are apart)
        real apex = top_[i];
        for (std::size_t k = before; k-- > now;) {
          if (k + 1 < before) apex = max_of(apex, seg[k]);
          land(i, k, vol, xu, apex);
        }
        // Level now - 1 is on top: its segment now runs to this sample.
        if (now > 0) top_[i] = max_of(max_of(seg[now - 1], apex), z);
      }
      below_[i] = static_cast<std::uint32_t>(now);
    }
    xbelow_[now * nx_ + xb] += vol * g.vx[i] * dt;
    xvol_[now * nx_ + xb] += vol * dt;
  }
  const real bin_volume = p_.lx * kBoxThickness * p_.dz;
  if (volume) {
    for (std::size_t b = 0; b < nz_; ++b) vf_[b] += vf_tmp_[b] / bin_volume * vf_pending_;
    vf_time_ += vf_pending_;
    vf_pending_ = 0;
    vf_phase_ = 0;
  }
  q /= p_.phi_b * p_.lx;
  q_sum_ += q * dt;
  duration_ += dt;
  ++samples_;
  return q;
}

void TransportDiagnostics::add_collisions(std::span<const real> heights) {
  const real inv_dz = 1 / p_.dz;
  for (real z : heights) {
    const real zb = std::floor(z * inv_dz);
    if (zb >= 0 && zb < static_cast<real>(nz_)) coll_[static_cast<std::size_t>(zb)] += 1;
  }
}

void TransportDiagnostics::reorder(std::span<const std::uint32_t> order) {
  const std::size_t n = x_prev_.size(), L = p_.levels;
  if (order.size() != n) throw std::invalid_argument("TransportDiagnostics::reorder: the number of grains changed");
  permute(x_prev_, order, scratch_);
  permute(x_unwrapped_, order, scratch_);
  permute(below_, order, scratch_u32_);
  permute(top_, order, scratch_);
  for (auto* v : {&x_up_, &seg_}) {  // the meaningful part of each row only: k < below_
    scratch_rows_.resize(n * L);
    for (std::size_t k = 0; k < n; ++k)
      std::copy_n(v->begin() + static_cast<std::ptrdiff_t>(std::size_t{order[k]} * L), below_[k],
                  scratch_rows_.begin() + static_cast<std::ptrdiff_t>(k * L));
    v->swap(scratch_rows_);
  }
}

DiagnosticsBlock TransportDiagnostics::take_block() {
  DiagnosticsBlock b;
  b.duration = duration_;
  b.samples = samples_;
  const real T = duration_ > 0 ? duration_ : kNaN;
  const real area = p_.lx * kBoxThickness;
  const real prof = 1 / (p_.phi_b * area * p_.dz * T);
  b.q_s = q_sum_ / T;
  b.phi.resize(nz_), b.flux.resize(nz_), b.volume_fraction.resize(nz_), b.collisions.resize(nz_);
  for (std::size_t k = 0; k < nz_; ++k) {
    b.phi[k] = phi_[k] * prof;
    b.flux[k] = flux_[k] * prof;
    b.volume_fraction[k] = vf_[k] / (vf_time_ > 0 ? vf_time_ : kNaN);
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
  b.short_hops = scaled(short_);
  b.erosion = scaled(ero_);
  b.deposition = scaled(dep_);
  b.hop_flux = scaled(hop_flux_);
  b.hops = hops_;
  // Along x.
  const real per_bin = 1 / (p_.phi_b * kBoxThickness * dx_ * T), per_width = 1 / (p_.phi_b * kBoxThickness * T);
  b.x_erosion.resize(xero_.size()), b.x_deposition.resize(xdep_.size()), b.x_hop_flux.resize(xhflux_.size());
  for (std::size_t j = 0; j < xero_.size(); ++j) {
    b.x_erosion[j] = xero_[j] * per_bin;
    b.x_deposition[j] = xdep_[j] * per_bin;
    b.x_hop_flux[j] = xhflux_[j] * per_width;
  }
  b.x_flux_below.assign(L * nx_, 0);
  b.x_flux.assign(nx_, 0);
  for (std::size_t j = 0; j < nx_; ++j) {
    real below = 0;  // the grains with at most k levels at or below them are under level k
    for (std::size_t k = 0; k < L; ++k) {
      below += xbelow_[k * nx_ + j];
      b.x_flux_below[k * nx_ + j] = below * per_bin;
    }
    b.x_flux[j] = (below + xbelow_[L * nx_ + j]) * per_bin;
  }
  // Bed profiles: the volume per bin under each level (cumulative over the rows), less its mean.
  b.x_bed_below.assign(L * nx_, 0);
  b.x_bed.assign(nx_, 0);
  std::vector<real> cum(nx_, 0);
  for (std::size_t k = 0; k <= L; ++k) {
    real tot = 0;
    for (std::size_t j = 0; j < nx_; ++j) cum[j] += xvol_[k * nx_ + j], tot += cum[j];
    real* out = k < L ? b.x_bed_below.data() + k * nx_ : b.x_bed.data();
    for (std::size_t j = 0; j < nx_; ++j) out[j] = (cum[j] / (dx_ * kBoxThickness) - tot / (p_.lx * kBoxThickness)) / (p_.phi_b * T);
  }
  duration_ = q_sum_ = 0;
  vf_time_ = 0;  // (vf_pending_ carries over: the next block's first volume sample stands for it)
  samples_ = 0;
  for (const auto& [name, v] : sums(*this)) std::fill(v->begin(), v->end(), 0);
  return b;
}

// The checkpoint holds the hops as one take-off x and one apex per grain and level (x_up, apex;
// NaN at the levels above the grain), the apexes being the maxima of the segments above: the same
// format as when every level kept its own running apex, and read back as segment maxima (the
// apexes of the levels under a grain do not increase with the level, so that the max of the
// apexes of k .. below - 1 is the apex of k).
void TransportDiagnostics::save_state(StateOut& s) const {
  const std::size_t n = x_prev_.size(), L = p_.levels;
  s.put("x_prev", std::span<const real>(x_prev_));
  s.put("x_unwrapped", std::span<const real>(x_unwrapped_));
  const std::vector<std::uint64_t> below(below_.begin(), below_.end());
  s.put("below", std::span<const std::uint64_t>(below));
  std::vector<real> x_up(n * L, kNaN), apex(n * L, kNaN);
  for (std::size_t i = 0; i < n; ++i) {
    real a = top_[i];
    for (std::size_t k = below_[i]; k-- > 0;) {
      if (k + 1 < below_[i]) a = max_of(a, seg_[i * L + k]);
      x_up[i * L + k] = x_up_[i * L + k];
      apex[i * L + k] = a;
    }
  }
  s.put("x_up", std::span<const real>(x_up));
  s.put("apex", std::span<const real>(apex));
  s.put("duration", duration_);
  s.put("q_sum", q_sum_);
  s.put("volume_pending", vf_pending_);
  s.put("volume_time", vf_time_);
  s.put("volume_phase", static_cast<std::uint64_t>(vf_phase_));
  s.put("samples", static_cast<std::uint64_t>(samples_));
  for (const auto& [name, v] : sums(*this)) s.put(name, std::span<const real>(*v));
}

void TransportDiagnostics::load_state(const StateIn& s) {
  const std::size_t n = x_prev_.size(), L = p_.levels, nl = x_up_.size();
  s.get("x_prev", x_prev_, n);
  s.get("x_unwrapped", x_unwrapped_, n);
  std::vector<std::uint64_t> below;
  s.get("below", below, n);
  for (std::size_t i = 0; i < n; ++i) {
    if (below[i] > L) s.fail(fmt::format("below: grain {} has {} levels under it, of {} levels", i, below[i], L));
    below_[i] = static_cast<std::uint32_t>(below[i]);
  }
  s.get("x_up", x_up_, nl);
  s.get("apex", seg_, nl);  // each level's apex as its segment max: the max over k .. below - 1 is the same
  for (std::size_t i = 0; i < n; ++i) top_[i] = below_[i] > 0 ? seg_[i * L + below_[i] - 1] : kNaN;
  duration_ = s.get_real("duration");
  q_sum_ = s.get_real("q_sum");
  if (s.has("volume_time")) {
    vf_pending_ = s.get_real("volume_pending");
    vf_time_ = s.get_real("volume_time");
    vf_phase_ = static_cast<std::size_t>(s.get_uint("volume_phase"));
  } else {  // written by a build that sampled the volume fraction at every sample
    vf_pending_ = 0;
    vf_time_ = duration_;
    vf_phase_ = 0;
  }
  samples_ = static_cast<std::size_t>(s.get_uint("samples"));
  for (const auto& [name, v] : sums(*this)) s.get(name, *v, v->size());
}

}  // namespace ripples
