#include "ripples/sim/transport_output.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

#include <fmt/format.h>

#include "ripples/analysis/statistics.hpp"
#include "ripples/io/checkpoint.hpp"

namespace ripples {

namespace {

constexpr real kProfileAbove = 200;  // [d] the profiles reach this far above the initial bed surface

TransportDiagnosticsParams make_params(const Config& cfg, real phi_b, real bed_surface) {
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
  return p;
}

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
  return s;
}

std::string summary_toml(const TransportSummary& s) {
  std::string t = "# Steady-state transport of this run (ripples, docs/transport.md): value and standard error.\n";
  t += fmt::format("steady = {}\nsteady_start = {:.17g}\nblocks = {}\n", s.steady ? "true" : "false", s.steady_start,
                   s.blocks);
  auto pair = [&](const char* name, real v, real e) { t += fmt::format("{} = [{:.17g}, {:.17g}]\n", name, v, e); };
  auto num = [&](const char* name, real v) {
    t += std::isfinite(v) ? fmt::format("{} = {:.17g}\n", name, v) : fmt::format("{} = nan\n", name);
  };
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
  } else {
    num("q_s", s.q_s);
  }
  return t;
}

TransportRecorder::TransportRecorder(const Config& cfg, Simulation& sim, RunOutput& out, real bed_surface,
                                     std::uint64_t expected_samples)
    : cfg_(cfg),
      out_(out),
      diag_(make_params(cfg, sim.wind()->phi_b(), bed_surface), sim.grains()),
      every_(cfg.diagnostics.every),
      t_last_(sim.time()),
      block_start_(sim.time()) {
  sim.log_collisions(cfg.diagnostics.collision_speed);
  sim.clear_collisions();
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
  q_time_.reserve(expected_samples + 1);
  q_series_.reserve(expected_samples + 1);
}

void TransportRecorder::after_step(Simulation& sim) {
  if (sim.step_count() % every_ != 0) return;
  const auto t0 = std::chrono::steady_clock::now();
  const real t = sim.time();
  for (const auto& c : sim.collisions()) diag_.add_collisions(c);
  sim.clear_collisions();
  const real q = diag_.sample(sim.grains(), t - t_last_);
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
                    std::pair{"deposition", &b.deposition}, std::pair{"hop_flux", &b.hop_flux}, std::pair{"hops", &b.hops}};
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
  block_start_times_ = s.get_reals("block_start_times");
  const StateIn blocks = s.group("blocks");
  blocks_.clear();
  for (std::size_t i = 0; i < block_start_times_.size(); ++i) {
    const StateIn b = blocks.group(fmt::format("{:06d}", i));
    DiagnosticsBlock blk;
    blk.duration = b.get_real("duration");
    blk.samples = static_cast<std::size_t>(b.get_uint("samples"));
    blk.q_s = b.get_real("q_s");
    for (const auto& [name, v] : block_fields(blk)) *v = b.get_reals(name);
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
  out_.write_array("/diagnostics/summary/z_bed", std::vector<real>{s.z_bed});
  out_.write_array("/diagnostics/summary/levels_used", std::vector<real>{s.level_bed, s.level_upper});
  const std::filesystem::path path = std::filesystem::path(dir) / "summary.toml";
  std::ofstream f(path);
  f << summary_toml(s);
  if (!f) throw IoError(fmt::format("cannot write {}", path.string()));
  return s;
}

}  // namespace ripples
