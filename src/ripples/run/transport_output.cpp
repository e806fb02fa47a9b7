#include "ripples/run/transport_output.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <complex>
#include <filesystem>
#include <numbers>
#include <fstream>
#include <limits>

#include <fmt/format.h>

#include "ripples/analysis/bed_analysis.hpp"
#include "ripples/config/toml_file.hpp"
#include "ripples/analysis/statistics.hpp"
#include "ripples/io/checkpoint.hpp"

namespace ripples {

namespace {
constexpr real kProfileAbove = 200;  // [d] the profiles reach this far above the initial bed surface
}  // namespace

TransportDiagnosticsParams make_diagnostics_params(const Config& cfg, real phi_b, real bed_surface) {
  const DiagnosticsConfig& d = cfg.diagnostics;
  TransportDiagnosticsParams p;
  p.lx = cfg.domain.lx;
  p.phi_b = phi_b;
  p.dz = d.dz;
  p.z_max = std::min<real>(cfg.domain.height, bed_surface + kProfileAbove);
  p.level_min = bed_surface + d.level_min;
  p.level_step = d.level_step;
  p.levels = static_cast<std::size_t>(std::floor((d.level_max - d.level_min) / d.level_step + 1e-9)) + 1;
  p.reptation_height = d.reptation_height;
  p.x_bin = d.x_bin;
  p.volume_every = static_cast<std::size_t>(d.volume_every);
  return p;
}

namespace {

// Mean and error of column j of the blocks' vectors `field`.
template <class Get>
MeanError column_mean(std::span<const DiagnosticsBlock* const> blocks, Get get) {
  std::vector<real> v;
  v.reserve(blocks.size());
  for (const DiagnosticsBlock* b : blocks) v.push_back(get(*b));
  return mean_with_error(v);
}

std::size_t nearest_level(const TransportDiagnosticsParams& p, real z) {
  const real k = std::round((z - p.level_min) / p.level_step);
  if (!(k > 0)) return 0;
  return std::min<std::size_t>(static_cast<std::size_t>(k), p.levels - 1);
}

const std::complex<real> kNaNc(std::numeric_limits<real>::quiet_NaN(), std::numeric_limits<real>::quiet_NaN());

// Periodic linear interpolation of f (values at the bin centres (j + 1/2) dx) at x.
real interpolate_periodic(std::span<const real> f, real dx, real x) {
  const auto n = static_cast<real>(f.size());
  real u = x / dx - real(0.5);
  u -= n * std::floor(u / n);
  auto j0 = static_cast<std::size_t>(u);
  if (j0 >= f.size()) j0 = 0;
  const real w = u - static_cast<real>(j0);
  const std::size_t j1 = j0 + 1 == f.size() ? 0 : j0 + 1;
  return (1 - w) * f[j0] + w * f[j1];
}

// The growth-rate split (GrowthSplit) over the blocks from average_start, at level kb, and the
// profiles at that level in the frame of the mode (into arrays, if given).
GrowthSplit growth_split(const Config& cfg, const TransportDiagnosticsParams& p, std::size_t kb,
                         std::span<const real> block_start, std::span<const DiagnosticsBlock> blocks,
                         std::vector<std::pair<std::string, std::vector<real>>>* arrays) {
  GrowthSplit s;
  std::vector<const DiagnosticsBlock*> use;
  std::vector<real> t_mid;
  for (std::size_t b = 0; b < blocks.size(); ++b)
    if (block_start[b] + 1e-9 >= cfg.output.average_start && blocks[b].duration > 0 && !blocks[b].x_bed.empty()) {
      use.push_back(&blocks[b]);
      t_mid.push_back(block_start[b] + blocks[b].duration / 2);
    }
  if (use.size() < 3) return s;
  const std::size_t nx = use.front()->x_bed.size();
  const real L = p.lx, dx = L / static_cast<real>(nx);
  std::size_t m = 0;
  if (cfg.bed.shape == BedShape::sine) {
    m = static_cast<std::size_t>(cfg.bed.wavenumber_mode);
  } else {
    real best = 0;
    for (std::size_t j = 1; 2 * j < nx; ++j)
      if (const real a = std::abs(project_mode(use.back()->x_bed, L, j)); a > best) best = a, m = j;
  }
  if (m == 0 || 2 * m >= nx) return s;
  const real k = 2 * std::numbers::pi_v<real> * static_cast<real>(m) / L;
  const std::complex<real> minus_ik(0, -k);
  const std::size_t N = use.size();
  std::vector<std::complex<real>> z(N), flux(N);
  std::vector<real> amp(N), phase(N);
  for (std::size_t i = 0; i < N; ++i) {
    const std::complex<real> zb = project_mode(use[i]->x_bed, L, m);
    if (!(std::abs(zb) > 0)) return s;
    amp[i] = std::abs(zb), phase[i] = std::arg(zb);
  }
  // The denominators: the mode as fitted over the window, |Z^| = exp(a + sigma t), arg Z^ = p0 + w t
  // (the blocks' own Z^ carry the noise of the grains in flight, which a ratio would amplify).
  std::vector<real> log_amp(N), unwrapped(phase);
  for (std::size_t i = 0; i < N; ++i) log_amp[i] = std::log(amp[i]);
  for (std::size_t i = 1; i < N; ++i) {
    const real two_pi = 2 * std::numbers::pi_v<real>;
    unwrapped[i] = unwrapped[i - 1] + (phase[i] - phase[i - 1]) - two_pi * std::round((phase[i] - phase[i - 1]) / two_pi);
  }
  const LineFit fa = fit_line(t_mid, log_amp), fp = fit_line(t_mid, unwrapped);
  for (std::size_t i = 0; i < N; ++i) {
    z[i] = std::polar(std::exp(fa.a + fa.b * t_mid[i]), fp.a + fp.b * t_mid[i]);
    flux[i] = use[i]->x_flux.size() == nx ? minus_ik * project_mode(use[i]->x_flux, L, m) / z[i] : kNaNc;
  }
  std::vector<real> d(nx);
  auto net = [&](const DiagnosticsBlock& b, std::size_t level, std::size_t pop) {
    const std::size_t row = (level * 2 + pop) * nx;
    for (std::size_t j = 0; j < nx; ++j) d[j] = b.x_deposition[row + j] - b.x_erosion[row + j];
    return project_mode(d, L, m);
  };
  // The split at one level: each part's growth rate Re r and speed -Im r / k, per block.
  auto at_level = [&](std::size_t level, GrowthSplit& g) {
    std::vector<std::complex<real>> parts[6];  // reptation, saltation, below, hops, total, rest
    for (std::size_t i = 0; i < N; ++i) {
      const DiagnosticsBlock& b = *use[i];
      const std::complex<real> rep = net(b, level, kReptation) / z[i], sal = net(b, level, kSaltation) / z[i];
      const std::complex<real> below =
          minus_ik * project_mode(std::span<const real>(b.x_flux_below).subspan(level * nx, nx), L, m) / z[i];
      const std::complex<real> hops = rep + sal, total = hops + below;
      for (auto [v, j] : {std::pair{rep, 0}, {sal, 1}, {below, 2}, {hops, 3}, {total, 4}, {flux[i] - total, 5}})
        parts[j].push_back(v);
    }
    auto growth = [&](int j) {
      std::vector<real> v(N);
      for (std::size_t i = 0; i < N; ++i) v[i] = parts[j][i].real();
      return mean_with_error(v);
    };
    auto speed = [&](int j) {
      std::vector<real> v(N);
      for (std::size_t i = 0; i < N; ++i) v[i] = -parts[j][i].imag() / k;
      return mean_with_error(v);
    };
    g.reptation = growth(0), g.saltation = growth(1), g.below = growth(2), g.hops = growth(3), g.total = growth(4);
    g.rest = growth(5);
    g.speed_reptation = speed(0), g.speed_saltation = speed(1), g.speed_below = speed(2), g.speed_total = speed(4);
    g.speed_rest = speed(5);
    g.level = p.level(level);
    // The rate of the mode of the bed below the level, Z_<^: with w = Z_<^ / Z^ (fitted), it is
    // (dw/dt + lambda w) Z^, lambda = d ln Z^/dt; dw/dt from a straight line through the blocks.
    std::vector<real> wr(N), wi(N);
    for (std::size_t i = 0; i < N; ++i) {
      const std::complex<real> w =
          project_mode(std::span<const real>(use[i]->x_bed_below).subspan(level * nx, nx), L, m) / z[i];
      wr[i] = w.real(), wi[i] = w.imag();
    }
    const LineFit lr = fit_line(t_mid, wr), li = fit_line(t_mid, wi);
    const MeanError mr = mean_with_error(wr), mi = mean_with_error(wi);
    const std::complex<real> lambda(fa.b, fp.b), wbar(mr.mean, mi.mean);
    const std::complex<real> rate = lambda * wbar + std::complex<real>(lr.b, li.b);
    const real werr = std::abs(lambda) * std::hypot(mr.error, mi.error);
    g.bed_below = {rate.real(), std::hypot(std::sqrt(lr.var_b), werr), N};
    g.speed_bed_below = {-rate.imag() / k, std::hypot(std::sqrt(li.var_b), werr) / k, N};
  };
  s.mode = m, s.blocks = N, s.wavelength = L / static_cast<real>(m);
  at_level(kb, s);
  {
    std::vector<real> v(N), c(N);
    for (std::size_t i = 0; i < N; ++i) v[i] = flux[i].real(), c[i] = -flux[i].imag() / k;
    s.flux = mean_with_error(v), s.speed_flux = mean_with_error(c);
  }
  s.profile = growth_rate(t_mid, amp);
  s.speed_profile = phase_speed(t_mid, phase, k);
  if (arrays) {
    // Every level's split (value, error), for choosing the level and seeing where it closes.
    const std::size_t nl = p.levels;
    std::vector<real> lz(nl), cols[14];
    for (auto& c : cols) c.resize(nl);
    for (std::size_t l = 0; l < nl; ++l) {
      GrowthSplit g;
      at_level(l, g);
      lz[l] = g.level;
      const MeanError* me[7] = {&g.reptation, &g.saltation, &g.below, &g.hops, &g.total, &g.rest, &g.bed_below};
      for (int j = 0; j < 7; ++j) cols[2 * j][l] = me[j]->mean, cols[2 * j + 1][l] = me[j]->error;
    }
    arrays->emplace_back("split_levels/z", lz);
    const char* names[7] = {"sigma_reptation", "sigma_saltation", "sigma_below", "sigma_hops",
                            "sigma_total",     "sigma_rest",      "sigma_bed_below"};
    for (int j = 0; j < 7; ++j) {
      arrays->emplace_back(std::string("split_levels/") + names[j], cols[2 * j]);
      arrays->emplace_back(std::string("split_levels/") + names[j] + "_error", cols[2 * j + 1]);
    }
  }
  if (!arrays) return s;
  // The frame of the mode: xi = x - x_c, x_c the crest (k x_c + arg Z^ = 0, the block's own phase)
  // nearest above x = 0.
  const real lambda = s.wavelength;
  std::vector<real> xi(nx);
  for (std::size_t j = 0; j < nx; ++j) xi[j] = (static_cast<real>(j) + real(0.5)) * dx;
  arrays->emplace_back("ripple_frame/xi", xi);
  std::vector<real> crest(N);
  for (std::size_t i = 0; i < N; ++i) {
    real xc = -phase[i] / k;
    xc -= lambda * std::floor(xc / lambda);
    crest[i] = xc;
  }
  arrays->emplace_back("ripple_frame/crest", crest);
  arrays->emplace_back("ripple_frame/time", t_mid);
  auto framed = [&](const std::string& name, auto field, std::size_t offset) {
    std::vector<real> mean(nx), err(nx), col(N);
    for (std::size_t j = 0; j < nx; ++j) {
      for (std::size_t i = 0; i < N; ++i)
        col[i] = interpolate_periodic(std::span<const real>(use[i]->*field).subspan(offset, nx), dx, crest[i] + xi[j]);
      const MeanError me = mean_with_error(col);
      mean[j] = me.mean, err[j] = me.error;
    }
    arrays->emplace_back("ripple_frame/" + name, mean);
    arrays->emplace_back("ripple_frame/" + name + "_error", err);
  };
  framed("bed", &DiagnosticsBlock::x_bed, 0);
  framed("erosion_reptation", &DiagnosticsBlock::x_erosion, (kb * 2 + kReptation) * nx);
  framed("erosion_saltation", &DiagnosticsBlock::x_erosion, (kb * 2 + kSaltation) * nx);
  framed("deposition_reptation", &DiagnosticsBlock::x_deposition, (kb * 2 + kReptation) * nx);
  framed("deposition_saltation", &DiagnosticsBlock::x_deposition, (kb * 2 + kSaltation) * nx);
  framed("hop_flux_reptation", &DiagnosticsBlock::x_hop_flux, (kb * 2 + kReptation) * nx);
  framed("hop_flux_saltation", &DiagnosticsBlock::x_hop_flux, (kb * 2 + kSaltation) * nx);
  framed("flux_below", &DiagnosticsBlock::x_flux_below, kb * nx);
  framed("flux", &DiagnosticsBlock::x_flux, 0);
  return s;
}

void write_split(RunOutput& out, const GrowthSplit& s) {
  const std::string g = "/diagnostics/summary/split/";
  out.write_array(g + "mode", std::vector<real>{static_cast<real>(s.mode), s.wavelength, s.level,
                                                static_cast<real>(s.blocks)});
  auto put = [&](const char* name, const MeanError& v) { out.write_array(g + name, std::vector<real>{v.mean, v.error}); };
  growth_split_fields(s, put);
}

}  // namespace

TransportSummary summarize(const Config& cfg, const TransportDiagnosticsParams& p, std::span<const real> q_time,
                           std::span<const real> q_series, std::span<const real> block_start,
                           std::span<const DiagnosticsBlock> blocks,
                           std::vector<std::pair<std::string, std::vector<real>>>* arrays) {
  TransportSummary s;
  // Steady state from the q_s samples, in batches of about 0.5 sqrt(d/g).
  std::size_t batch = 5;
  if (q_time.size() > 1) {
    const real dt = (q_time.back() - q_time.front()) / static_cast<real>(q_time.size() - 1);
    if (dt > 0) batch = std::max<std::size_t>(5, static_cast<std::size_t>(0.5 / dt));
  }
  const SteadyState ss = mser_steady_state(q_series, batch);
  s.steady = ss.steady;
  if (q_series.size() > ss.start) {
    const Drift drift = drift_test(q_series.subspan(ss.start));
    s.q_s_drift = drift.change, s.q_s_drift_error = drift.change_error;
    s.drift_t = drift.t, s.drift_ratio = drift.eta;
    s.drifting = drift.drifting;
    if (drift.drifting) s.steady = false;
  }
  s.steady_start = q_time.empty() ? 0 : q_time[std::min(ss.start, q_time.size() - 1)];
  std::vector<const DiagnosticsBlock*> use;
  for (std::size_t b = 0; b < blocks.size(); ++b)
    if (block_start[b] + 1e-9 >= s.steady_start) use.push_back(&blocks[b]);
  s.blocks = use.size();
  if (q_series.size() > ss.start) {
    const BlockedError be = blocked_mean(q_series.subspan(ss.start));
    s.q_s_blocked_error = be.value.error;
  }
  const real nan = std::numeric_limits<real>::quiet_NaN();
  if (use.empty()) {
    s.q_s = s.q_s_error = s.erosion_rate = s.erosion_rate_error = nan;
    return s;
  }
  const MeanError q = column_mean(use, [](const DiagnosticsBlock& b) { return b.q_s; });
  s.q_s = q.mean, s.q_s_error = q.error;
  // Profiles.
  const std::size_t nz = use.front()->phi.size();
  auto profile = [&](auto member, const char* name) {
    std::vector<real> m(nz), e(nz);
    for (std::size_t k = 0; k < nz; ++k) {
      const MeanError me = column_mean(use, [&](const DiagnosticsBlock& b) { return (b.*member)[k]; });
      m[k] = me.mean, e[k] = me.error;
    }
    if (arrays) {
      arrays->emplace_back(name, m);
      arrays->emplace_back(std::string(name) + "_error", e);
    }
    return std::pair{m, e};
  };
  const auto [phi, phi_err] = profile(&DiagnosticsBlock::phi, "phi");
  profile(&DiagnosticsBlock::flux, "flux");
  profile(&DiagnosticsBlock::volume_fraction, "volume_fraction");
  const auto [coll, coll_err] = profile(&DiagnosticsBlock::collisions, "collision_rate");
  const std::size_t kmax = static_cast<std::size_t>(std::max_element(phi.begin(), phi.end()) - phi.begin());
  s.z_bed = (static_cast<real>(kmax) + real(0.5)) * p.dz;
  s.erosion_rate = phi[kmax], s.erosion_rate_error = phi_err[kmax];
  if (arrays) {
    real total = 0;
    for (real c : coll) total += c * p.dz;
    std::vector<real> pc(nz);
    for (std::size_t k = 0; k < nz; ++k) pc[k] = total > 0 ? coll[k] / total : 0;
    arrays->emplace_back("p_coll", pc);
  }
  // Hop levels: the bed (nearest to the maximum of phi) and the upper layer.
  const std::size_t kb = nearest_level(p, s.z_bed), ku = nearest_level(p, s.z_bed + cfg.diagnostics.upper_altitude);
  s.level_bed = p.level(kb), s.level_upper = p.level(ku);
  const MeanError rep = column_mean(use, [&](const DiagnosticsBlock& b) { return b.deposition[kb * 2 + kReptation]; });
  const MeanError sal = column_mean(use, [&](const DiagnosticsBlock& b) { return b.deposition[kb * 2 + kSaltation]; });
  // The share of reptation as a ratio of means, R / (R + S), with the ratio estimator's error:
  // the error of the mean of R_b - r (R_b + S_b) over the blocks, divided by the mean of R + S.
  const real total = rep.mean + sal.mean;
  const real r = total > 0 ? rep.mean / total : std::numeric_limits<real>::quiet_NaN();
  const MeanError resid = column_mean(use, [&](const DiagnosticsBlock& b) {
    return b.deposition[kb * 2 + kReptation] - r * (b.deposition[kb * 2] + b.deposition[kb * 2 + 1]);
  });
  const MeanError share{r, total > 0 ? resid.error / total : std::numeric_limits<real>::quiet_NaN(), use.size()};
  s.reptation_rate = rep.mean, s.reptation_rate_error = rep.error;
  s.saltation_rate = sal.mean, s.saltation_rate_error = sal.error;
  s.reptation_share = share.mean, s.reptation_share_error = share.error;
  if (arrays) {
    auto level_array = [&](auto member, std::size_t k, std::size_t width, const std::string& name) {
      std::vector<real> m(width), e(width);
      for (std::size_t j = 0; j < width; ++j) {
        const MeanError me = column_mean(use, [&](const DiagnosticsBlock& b) { return (b.*member)[k * width + j]; });
        m[j] = me.mean, e[j] = me.error;
      }
      arrays->emplace_back(name, m);
      arrays->emplace_back(name + "_error", e);
    };
    level_array(&DiagnosticsBlock::psi, kb, p.length_bins, "psi_bed");
    level_array(&DiagnosticsBlock::psi, ku, p.length_bins, "psi_upper");
    level_array(&DiagnosticsBlock::hop_height, kb, p.height_bins, "hop_height_bed");
    level_array(&DiagnosticsBlock::erosion, kb, 2, "erosion_bed");
    level_array(&DiagnosticsBlock::deposition, kb, 2, "deposition_bed");
    level_array(&DiagnosticsBlock::hop_flux, kb, 2, "hop_flux_bed");
    level_array(&DiagnosticsBlock::hop_flux, ku, 2, "hop_flux_upper");
    // Every level's mean psi (L x Nl, level-major) and the downward flux through each level.
    std::vector<real> psi_all(p.levels * p.length_bins), landing(p.levels), landing_err(p.levels);
    for (std::size_t k = 0; k < p.levels; ++k) {
      for (std::size_t j = 0; j < p.length_bins; ++j)
        psi_all[k * p.length_bins + j] =
            column_mean(use, [&](const DiagnosticsBlock& b) { return b.psi[k * p.length_bins + j]; }).mean;
      const MeanError lr =
          column_mean(use, [&](const DiagnosticsBlock& b) { return b.deposition[k * 2] + b.deposition[k * 2 + 1]; });
      landing[k] = lr.mean, landing_err[k] = lr.error;
    }
    arrays->emplace_back("psi", psi_all);
    arrays->emplace_back("landing_rate", landing);
    arrays->emplace_back("landing_rate_error", landing_err);
  }
  s.split = growth_split(cfg, p, kb, block_start, blocks, arrays);
  return s;
}

std::string summary_toml(const TransportSummary& s) {
  toml::table t;
  auto pair = [&](const char* name, real v, real e) { t.insert(name, toml_pair(v, e)); };
  auto num = [&](const char* name, real v) { t.insert(name, static_cast<double>(v)); };
  t.insert("steady", s.steady);
  num("steady_start", s.steady_start);
  t.insert("blocks", static_cast<std::int64_t>(s.blocks));
  t.insert("drifting", s.drifting);
  pair("q_s_drift", s.q_s_drift, s.q_s_drift_error);
  num("drift_t", s.drift_t);
  num("drift_ratio", s.drift_ratio);
  if (std::isfinite(s.q_s)) {
    pair("q_s", s.q_s, s.q_s_error);
    num("q_s_blocked_error", s.q_s_blocked_error);
    pair("erosion_rate", s.erosion_rate, s.erosion_rate_error);
    num("z_bed", s.z_bed);
    num("level_bed", s.level_bed);
    num("level_upper", s.level_upper);
    pair("reptation_rate", s.reptation_rate, s.reptation_rate_error);
    pair("saltation_rate", s.saltation_rate, s.saltation_rate_error);
    pair("reptation_share", s.reptation_share, s.reptation_share_error);
    if (s.split.mode > 0) {  // the growth-rate split of the followed bed mode (docs/ripples.md)
      const GrowthSplit& g = s.split;
      t.insert("split_mode", static_cast<std::int64_t>(g.mode));
      t.insert("split_blocks", static_cast<std::int64_t>(g.blocks));
      num("split_wavelength", g.wavelength);
      num("split_level", g.level);
      growth_split_fields(g, [&](const char* name, const MeanError& v) { pair(name, v.mean, v.error); });
    }
  } else {
    num("q_s", s.q_s);
  }
  return toml_text(t, "Steady-state transport of this run (ripples, docs/transport.md): value and standard error.");
}

TransportRecorder::TransportRecorder(const Config& cfg, const RunView& run, RunOutput& out, real bed_surface,
                                     std::uint64_t expected_samples)
    : cfg_(cfg),
      out_(out),
      diag_(make_diagnostics_params(cfg, run.wind->phi_b(), bed_surface), run.grains),
      every_(cfg.diagnostics.every),
      t_last_(run.time),
      block_start_(run.time) {
  const TransportDiagnosticsParams& p = diag_.params();
  std::vector<real> z(diag_.profile_bins()), levels(p.levels);
  for (std::size_t k = 0; k < z.size(); ++k) z[k] = (static_cast<real>(k) + real(0.5)) * p.dz;
  for (std::size_t k = 0; k < p.levels; ++k) levels[k] = p.level(k);
  out.write_array("/diagnostics/z", z);
  out.write_array("/diagnostics/levels", levels);
  out.write_array("/diagnostics/length_edges", diag_.length_edges());
  out.write_array("/diagnostics/height_edges", diag_.height_edges());
  out.write_array("/diagnostics/bed_surface", std::vector<real>{bed_surface});
  out.write_array("/diagnostics/reptation_height", std::vector<real>{p.reptation_height});
  std::vector<real> xc(diag_.x_bins());
  for (std::size_t j = 0; j < xc.size(); ++j) xc[j] = (static_cast<real>(j) + real(0.5)) * diag_.x_bin_width();
  out.write_array("/diagnostics/x", xc);
  q_time_.reserve(expected_samples + 1);
  q_series_.reserve(expected_samples + 1);
}

void TransportRecorder::record(const RunView& run) {
  if (!due_at_step(run.step)) return;
  const auto t0 = std::chrono::steady_clock::now();
  const real t = run.time;
  for (const auto& c : run.collisions) diag_.add_collisions(c);
  run.clear_collisions();
  const real q = diag_.sample(run.grains, t - t_last_);
  t_last_ = t;
  q_time_.push_back(t);
  q_series_.push_back(q);
  if (t + 1e-9 >= block_start_ + cfg_.diagnostics.block_time) close_block(t);
  seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void TransportRecorder::close_block(real t_end) {
  DiagnosticsBlock b = diag_.take_block();
  out_.append_value("/diagnostics/blocks/time_start", block_start_);
  out_.append_value("/diagnostics/blocks/time_end", t_end);
  out_.append_value("/diagnostics/blocks/q_s", b.q_s);
  out_.append_array_row("/diagnostics/blocks/phi", b.phi);
  out_.append_array_row("/diagnostics/blocks/flux", b.flux);
  out_.append_array_row("/diagnostics/blocks/volume_fraction", b.volume_fraction);
  out_.append_array_row("/diagnostics/blocks/collisions", b.collisions);
  out_.append_array_row("/diagnostics/blocks/psi", b.psi);
  out_.append_array_row("/diagnostics/blocks/hop_height", b.hop_height);
  out_.append_array_row("/diagnostics/blocks/erosion", b.erosion);
  out_.append_array_row("/diagnostics/blocks/deposition", b.deposition);
  out_.append_array_row("/diagnostics/blocks/hop_flux", b.hop_flux);
  out_.append_array_row("/diagnostics/blocks/short_hops", b.short_hops);
  out_.append_array_row("/diagnostics/blocks/hops", b.hops);
  out_.append_array_row("/diagnostics/blocks/x_erosion", b.x_erosion);
  out_.append_array_row("/diagnostics/blocks/x_deposition", b.x_deposition);
  out_.append_array_row("/diagnostics/blocks/x_hop_flux", b.x_hop_flux);
  out_.append_array_row("/diagnostics/blocks/x_flux_below", b.x_flux_below);
  out_.append_array_row("/diagnostics/blocks/x_flux", b.x_flux);
  out_.append_array_row("/diagnostics/blocks/x_bed", b.x_bed);
  out_.append_array_row("/diagnostics/blocks/x_bed_below", b.x_bed_below);
  block_start_times_.push_back(block_start_);
  blocks_.push_back(std::move(b));
  block_start_ = t_end;
}

namespace {
// The vectors of a block, by name, for the checkpoint.
template <class B>
auto block_fields(B& b) {
  return std::array{std::pair{"phi", &b.phi}, std::pair{"flux", &b.flux}, std::pair{"volume_fraction", &b.volume_fraction},
                    std::pair{"collisions", &b.collisions}, std::pair{"psi", &b.psi}, std::pair{"hop_height", &b.hop_height},
                    std::pair{"short_hops", &b.short_hops}, std::pair{"erosion", &b.erosion},
                    std::pair{"deposition", &b.deposition}, std::pair{"hop_flux", &b.hop_flux}, std::pair{"hops", &b.hops},
                    std::pair{"x_erosion", &b.x_erosion}, std::pair{"x_deposition", &b.x_deposition},
                    std::pair{"x_hop_flux", &b.x_hop_flux}, std::pair{"x_flux_below", &b.x_flux_below},
                    std::pair{"x_flux", &b.x_flux}, std::pair{"x_bed", &b.x_bed}, std::pair{"x_bed_below", &b.x_bed_below}};
}
}  // namespace

void TransportRecorder::save_state(StateOut& s) const {
  StateOut d = s.group("diagnostics");
  diag_.save_state(d);
  s.put("t_last", t_last_);
  s.put("block_start", block_start_);
  s.put("q_time", std::span<const real>(q_time_));
  s.put("q_series", std::span<const real>(q_series_));
  s.put("block_start_times", std::span<const real>(block_start_times_));
  StateOut blocks = s.group("blocks");
  for (std::size_t i = 0; i < blocks_.size(); ++i) {
    StateOut b = blocks.group(fmt::format("{:06d}", i));
    b.put("duration", blocks_[i].duration);
    b.put("samples", static_cast<std::uint64_t>(blocks_[i].samples));
    b.put("q_s", blocks_[i].q_s);
    for (const auto& [name, v] : block_fields(blocks_[i])) b.put(name, std::span<const real>(*v));
  }
}

void TransportRecorder::load_state(const StateIn& s) {
  diag_.load_state(s.group("diagnostics"));
  t_last_ = s.get_real("t_last");
  block_start_ = s.get_real("block_start");
  q_time_ = s.get_reals("q_time");
  q_series_ = s.get_reals("q_series");
  if (q_time_.size() != q_series_.size())
    s.fail(fmt::format("q_time holds {} values and q_series {}: they are sampled together", q_time_.size(),
                       q_series_.size()));
  block_start_times_ = s.get_reals("block_start_times");
  const StateIn blocks = s.group("blocks");
  blocks_.clear();
  // Each block's arrays have the lengths of a block of these diagnostics (summarize indexes them so).
  TransportDiagnostics probe = diag_;
  DiagnosticsBlock shape = probe.take_block();
  const auto lengths = block_fields(shape);
  for (std::size_t i = 0; i < block_start_times_.size(); ++i) {
    const StateIn b = blocks.group(fmt::format("{:06d}", i));
    DiagnosticsBlock blk;
    blk.duration = b.get_real("duration");
    blk.samples = static_cast<std::size_t>(b.get_uint("samples"));
    blk.q_s = b.get_real("q_s");
    const auto fields = block_fields(blk);
    for (std::size_t k = 0; k < fields.size(); ++k) b.get(fields[k].first, *fields[k].second, lengths[k].second->size());
    blocks_.push_back(std::move(blk));
  }
}

TransportSummary TransportRecorder::finish(const std::string& dir) {
  if (t_last_ - block_start_ >= real(0.5) * cfg_.diagnostics.block_time) close_block(t_last_);
  std::vector<std::pair<std::string, std::vector<real>>> arrays;
  const TransportSummary s =
      summarize(cfg_, diag_.params(), q_time_, q_series_, block_start_times_, blocks_, &arrays);
  out_.write_array("/diagnostics/q_series/time", q_time_);
  out_.write_array("/diagnostics/q_series/q_s", q_series_);
  for (const auto& [name, v] : arrays) out_.write_array("/diagnostics/summary/" + name, v);
  out_.write_array("/diagnostics/summary/q_s", std::vector<real>{s.q_s, s.q_s_error});
  out_.write_array("/diagnostics/summary/erosion_rate", std::vector<real>{s.erosion_rate, s.erosion_rate_error});
  out_.write_array("/diagnostics/summary/steady_start", std::vector<real>{s.steady_start, s.steady ? 1.0 : 0.0});
  out_.write_array("/diagnostics/summary/q_s_drift", std::vector<real>{s.q_s_drift, s.q_s_drift_error});
  out_.write_array("/diagnostics/summary/z_bed", std::vector<real>{s.z_bed});
  out_.write_array("/diagnostics/summary/levels_used", std::vector<real>{s.level_bed, s.level_upper});
  if (s.split.mode > 0) {
    write_split(out_, s.split);
    const GrowthSplit& g = s.split;
    fmt::print(stderr, "[split] mode {} at z = {:.2f} d over {} blocks: growth rate reptation {:.3g} +- {:.2g}, saltation "
               "{:.3g} +- {:.2g}, below the level {:.3g} +- {:.2g}, sum {:.3g} +- {:.2g}, rest above the level {:.3g} +- {:.2g}; "
               "the bed below the level {:.3g} +- {:.2g}; all grains' flux {:.3g} +- {:.2g}; fitted to the profile {:.3g} +- {:.2g} sqrt(g/d)\n",
               g.mode, g.level, g.blocks, g.reptation.mean, g.reptation.error, g.saltation.mean, g.saltation.error,
               g.below.mean, g.below.error, g.total.mean, g.total.error, g.rest.mean, g.rest.error, g.bed_below.mean,
               g.bed_below.error, g.flux.mean,
               g.flux.error, g.profile.mean, g.profile.error);
  }
  const std::filesystem::path path = std::filesystem::path(dir) / "summary.toml";
  std::ofstream f(path);
  f << summary_toml(s);
  if (!f) throw IoError(fmt::format("cannot write {}", path.string()));
  return s;
}

void TransportRecorder::end_of_run(const RunEnd& end) {
  const TransportSummary s = finish(end.dir);
  if (std::isfinite(s.q_s))
    fmt::print(stderr, "[transport] {}steady from t = {:.1f} ({} blocks): q_s = {:.4g} +- {:.2g}, erosion rate {:.4g} "
               "+- {:.2g} at z = {:.2f} d, reptation share {:.3f} +- {:.3f}\n", s.steady ? "" : "NOT ",
               s.steady_start, s.blocks, s.q_s, s.q_s_error, s.erosion_rate, s.erosion_rate_error, s.z_bed,
               s.reptation_share, s.reptation_share_error);
  if (s.drifting)
    fmt::print(stderr, "[transport] NOT steady: q_s still drifts after t = {:.1f} (trend {:.3g} +- {:.2g} over the rest "
               "of the run, t = {:.2f}; von Neumann ratio {:.2f}): a longer run is needed (docs/transport.md)\n",
               s.steady_start, s.q_s_drift, s.q_s_drift_error, s.drift_t, s.drift_ratio);
  const double wall = end.wall_seconds;
  fmt::print(stderr, "[transport] the diagnostics took {:.2f} s of the run's {:.1f} s ({:.1f} %)\n",
             seconds_, wall, 100 * seconds_ / wall);
}

}  // namespace ripples
