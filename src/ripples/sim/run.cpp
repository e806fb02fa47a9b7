#include "ripples/sim/run.hpp"

#include <chrono>
#include <filesystem>
#include <fstream>
#include <optional>
#include <unordered_map>

#include <fmt/format.h>

#include "ripples/analysis/bed_profile.hpp"
#include "ripples/analysis/transport.hpp"
#include "ripples/io/run_output.hpp"
#include "ripples/setup/bed.hpp"
#include "ripples/sim/progress.hpp"
#include "ripples/sim/simulation.hpp"
#include "ripples/sim/wind_output.hpp"

namespace ripples {

namespace {

namespace fs = std::filesystem;

const char* floor_name(FloorKind f) { return f == FloorKind::rough ? "rough" : "flat"; }

void ensure_writable_dir(const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw IoError(fmt::format("output.dir = \"{}\": cannot create it: {}", dir, ec.message()));
  const fs::path probe = fs::path(dir) / ".ripples_write_test";
  std::ofstream f(probe);
  if (!f) throw IoError(fmt::format("output.dir = \"{}\" is not writable", dir));
  f.close();
  fs::remove(probe, ec);
}

Bed build_initial(const Config& cfg) {
  ProgressMeter meter("settle", cfg.output.progress_interval);
  auto progress = [&](const Simulation& sim) { meter.update(sim.time(), 0, sim.step_count(), sim.grains().size()); };
  SettleReport rep;
  Bed bed = initial_bed(cfg, progress, &rep);
  if (cfg.bed.source == BedSource::pour)
    fmt::print(stderr, "[settle] bed of {} grains settled in {:.1f} sqrt(d/g) ({} steps), kinetic energy {:.2g} m g d per grain\n",
               bed.grains.count_free(), rep.time, rep.steps, rep.ke_per_grain);
  return bed;
}

std::vector<std::size_t> track_indices(const Config& cfg, const Grains& g) {
  std::unordered_map<std::uint64_t, std::size_t> where;
  for (std::size_t i = 0; i < g.size(); ++i) where[g.id[i]] = i;
  std::vector<std::size_t> idx;
  for (std::uint64_t id : cfg.output.track) {
    auto it = where.find(id);
    if (it == where.end())
      throw ConfigError(fmt::format("output.track: there is no grain with id {} (ids run from 0 to {})", id,
                                    g.size() == 0 ? 0 : g.size() - 1));
    idx.push_back(it->second);
  }
  return idx;
}

// Fires every `interval` of simulated time (interval 0: never).
struct Trigger {
  real interval, next = 0;
  bool due(real t) {
    if (interval <= 0 || t + 1e-12 < next) return false;
    next += interval;
    while (next <= t) next += interval;
    return true;
  }
};

}  // namespace

// phi_b for Z(x) and q_s, and the bed surface: measured on the initial bed (phi_b is its mean
// volume fraction between one diameter above the floor and two below the surface), phi_b
// replaced by wind.bed_volume_fraction if given. Without bed following: no surface (0).
BedMeasure initial_bed_measure(const Config& cfg, const Grains& g) {
  if (!cfg.wind.enabled) return {1, 0};
  if (!cfg.wind.bed_following) return {cfg.wind.bed_volume_fraction > 0 ? cfg.wind.bed_volume_fraction : 1, 0};
  const real floor_top = cfg.domain.floor == FloorKind::rough ? cfg.grain_size.diameter_max : 0;
  const Profile prof = volume_fraction_profile(g, cfg.domain.lx, 0.1, cfg.domain.height, true);
  const BedMeasure m = measure_bed(prof, floor_top + 1, 2);
  if (!(m.phi_b > 0.3 && m.surface > floor_top + 4))
    throw ConfigError(fmt::format(
        "wind: the initial bed has no bulk to measure its volume fraction on (phi = {:.3g}, surface at {:.3g} d); "
        "give wind.bed_volume_fraction, or wind.bed_following = false with it for a few grains",
        m.phi_b, m.surface));
  return {cfg.wind.bed_volume_fraction > 0 ? cfg.wind.bed_volume_fraction : m.phi_b, m.surface};
}

std::size_t make_bed(const Config& cfg, const std::string& path) {
  const Bed bed = build_initial(cfg);
  save_bed(path, bed.grains, {cfg.domain.lx, cfg.domain.height, floor_name(cfg.domain.floor)}, bed.springs);
  return bed.grains.size();
}

RunResult run_case(const Config& cfg) {
  RunResult res;
  res.dir = cfg.output.dir;
  ensure_writable_dir(res.dir);
  const std::string toml = to_toml(cfg);
  {
    std::ofstream f(fs::path(res.dir) / "config.toml");
    f << toml;
    if (!f) throw IoError(fmt::format("cannot write {}/config.toml", res.dir));
  }
  Bed bed = build_initial(cfg);
  res.bed_file = (fs::path(res.dir) / "bed.h5").string();
  save_bed(res.bed_file, bed.grains, {cfg.domain.lx, cfg.domain.height, floor_name(cfg.domain.floor)},
           bed.springs);

  const std::vector<std::size_t> tracked = track_indices(cfg, bed.grains);
  const SimParams params = make_sim_params(cfg, bed.grains);
  const BedMeasure bed_measure = initial_bed_measure(cfg, bed.grains);
  const real phi_b = bed_measure.phi_b;
  Simulation sim(std::move(bed.grains), params, bed.springs);
  if (cfg.wind.enabled) {
    sim.enable_wind(cfg.wind, phi_b, bed_measure.surface);
    const WindParams& w = sim.wind()->params();
    fmt::print(stderr, "[wind] s = {:.6g}, R = {:.4g}, u_* = {:.4g} sqrt(g d) (Shields {:.4g}), rho_f = {:.4g} m/d^3, "
               "nu = {:.4g} d sqrt(g d), phi_b = {:.3f}, bed surface at {:.2f} d{}\n",
               w.density_ratio, w.reynolds, w.u_star, w.shields(), w.rho_f(), w.nu(), phi_b, bed_measure.surface,
               cfg.wind.ramp_time > 0 ? fmt::format(", ramped over {} sqrt(d/g)", cfg.wind.ramp_time) : "");
  }
  res.run_file = (fs::path(res.dir) / "run.h5").string();
  std::vector<std::string> columns = {"time", "step", "kinetic_energy", "potential_energy", "elastic_energy",
                                      "contacts", "max_overlap"};
  if (cfg.wind.enabled) {
    columns.push_back("q_s");
    columns.push_back("u_star");
  }
  RunOutput out(res.run_file, toml, columns);
  if (!tracked.empty()) out.set_tracks(cfg.output.track);
  std::optional<WindRecorder> wind_out;
  if (cfg.wind.enabled) wind_out.emplace(cfg, sim, out);
  Trigger profiles{cfg.output.profile_interval};

  Trigger series{cfg.output.timeseries_interval}, snaps{cfg.output.snapshot_interval},
      tracks{cfg.output.track_interval};
  ProgressMeter meter("run", cfg.output.progress_interval);
  const std::size_t n_grains = sim.grains().size();
  std::uint64_t last_snapshot_step = UINT64_MAX;
  const auto t0 = std::chrono::steady_clock::now();
  const std::uint64_t nsteps = static_cast<std::uint64_t>(std::llround(cfg.time.duration / params.dt));
  fmt::print(stderr, "[run] {} grains, dt = {:.4g} sqrt(d/g), {} steps to t = {}\n", sim.grains().size(),
             params.dt, nsteps, cfg.time.duration);
  auto analyze = [&] {
    const real t = sim.time();
    if (series.due(t)) {
      const Energy e = sim.energy();
      std::vector<real> row = {t, static_cast<real>(sim.step_count()), e.kinetic, e.potential, e.elastic,
                               static_cast<real>(sim.last_contacts().contacts), sim.last_contacts().max_overlap};
      if (const Wind* w = sim.wind()) {
        row.push_back(sediment_flux(sim.grains(), cfg.domain.lx, w->phi_b()));
        row.push_back(w->current_u_star());
      }
      out.append_row(row);
    }
    if (snaps.due(t)) {
      out.write_snapshot(sim.step_count(), t, sim.grains());
      out.flush();
      last_snapshot_step = sim.step_count();
    }
    if (!tracked.empty() && tracks.due(t)) out.append_track_sample(t, sim.grains(), tracked);
    if (wind_out && profiles.due(t)) wind_out->sample(sim);
  };
  meter.update(0, cfg.time.duration, 0, n_grains);
  analyze();
  for (std::uint64_t n = 0; n < nsteps; ++n) {
    sim.step();
    analyze();
    meter.update(sim.time(), cfg.time.duration, sim.step_count(), n_grains);
  }
  meter.update(sim.time(), cfg.time.duration, sim.step_count(), n_grains, true);
  if (cfg.output.snapshot_interval > 0 && last_snapshot_step != sim.step_count())
    out.write_snapshot(sim.step_count(), sim.time(), sim.grains());
  if (wind_out) wind_out->finish();
  out.flush();
  res.steps = sim.step_count();
  res.sim_time = sim.time();
  res.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

}  // namespace ripples
