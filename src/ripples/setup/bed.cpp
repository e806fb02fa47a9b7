#include "ripples/setup/params.hpp"
#include "ripples/setup/bed.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

#include "ripples/analysis/bed_profile.hpp"
#include "ripples/core/box.hpp"
#include "ripples/io/run_output.hpp"
#include "ripples/engine/simulation.hpp"

namespace ripples {

real mean_grain_volume(const GrainSizeConfig& gs) {
  const real a = gs.diameter_min, b = gs.diameter_max;
  if (gs.distribution == "mono" || b <= a) return real(M_PI) / 6 * a * a * a;
  return real(M_PI) / 6 * (b * b * b * b - a * a * a * a) / (4 * (b - a));  // <D^3>, D uniform
}

real draw_diameter(const GrainSizeConfig& gs, std::mt19937_64& rng) {
  if (gs.distribution == "mono" || gs.diameter_max <= gs.diameter_min) return gs.diameter_min;
  std::uniform_real_distribution<real> u(gs.diameter_min, gs.diameter_max);
  return u(rng);
}

void add_rough_floor(Grains& g, const Config& cfg, std::mt19937_64& rng) {
  std::vector<real> dia;
  real length = 0;
  while (length < cfg.domain.lx) {
    dia.push_back(draw_diameter(cfg.grain_size, rng));
    length += dia.back();
  }
  if (dia.size() > 1 && length - cfg.domain.lx > 0.5 * dia.back()) {  // closer with one fewer
    length -= dia.back();
    dia.pop_back();
  }
  const real scale = cfg.domain.lx / length;  // within a few % of 1: small gaps or overlaps
  real x = 0;
  for (real d : dia) {
    g.add(d, wrap(x + 0.5 * d * scale, cfg.domain.lx), 0.5 * d, 0, 0, 0, true);
    x += d * scale;
  }
}

SettleReport settle(Simulation& sim, const Config& cfg, real min_time, const Progress& progress) {
  SettleReport rep;
  const real t0 = sim.time();
  const auto check_every = std::max<std::uint64_t>(1, static_cast<std::uint64_t>(0.1 / sim.params().dt));
  while (true) {
    sim.run_steps(check_every);
    rep.steps += check_every;
    rep.time = sim.time() - t0;
    rep.ke_per_grain = sim.kinetic_energy_per_free_grain();
    if (progress) progress(sim);
    if (rep.time >= min_time && rep.ke_per_grain < cfg.bed.ke_per_grain_tolerance) {
      rep.settled = true;
      return rep;
    }
    if (rep.time >= cfg.bed.max_settle_time) return rep;
  }
}

namespace {

// Free grains on a square lattice above the floor, with small random velocities.
void add_lattice(Grains& g, const Config& cfg, std::uint64_t count, real z0, std::mt19937_64& rng) {
  const real spacing = 1.05 * cfg.grain_size.diameter_max;
  const auto columns = std::max<std::uint64_t>(1, static_cast<std::uint64_t>(cfg.domain.lx / spacing));
  const real dx = cfg.domain.lx / static_cast<real>(columns);
  std::uniform_real_distribution<real> jitter(-0.1, 0.1);
  for (std::uint64_t k = 0; k < count; ++k) {
    const real x = (static_cast<real>(k % columns) + 0.5) * dx;
    const real z = z0 + (static_cast<real>(k / columns) + 0.5) * spacing;
    if (z + spacing > cfg.domain.height)
      throw std::runtime_error(fmt::format(
          "bed.count = {}: the grains do not fit below domain.height = {} even on a loose lattice",
          cfg.bed.count, cfg.domain.height));
    // One draw per statement: the order of evaluation of function arguments is unspecified
    // (g++ and clang differ), and a seed must pour the same bed with either. This is the order
    // g++ used, so beds poured before keep their grains.
    const real vz0 = jitter(rng);
    const real vx0 = jitter(rng);
    const real dia = draw_diameter(cfg.grain_size, rng);
    g.add(dia, x, z, vx0, vz0, 0, false);
  }
}

Bed settled_or_throw(Simulation& sim, const Config& cfg, real min_time, const Progress& progress,
                        SettleReport* report) {
  const SettleReport rep = settle(sim, cfg, min_time, progress);
  if (report) {
    report->time += rep.time;
    report->steps += rep.steps;
    report->ke_per_grain = rep.ke_per_grain;
    report->settled = rep.settled;
  }
  if (!rep.settled)
    throw std::runtime_error(fmt::format(
        "the bed did not settle: kinetic energy per grain {:.3g} m g d after {:.4g} sqrt(d/g), "
        "above bed.ke_per_grain_tolerance = {:.3g}; raise bed.max_settle_time or the tolerance",
        rep.ke_per_grain, rep.time, cfg.bed.ke_per_grain_tolerance));
  return {sim.grains(), sim.springs()};
}

real bed_floor_top(const Config& cfg) {
  return cfg.domain.floor == FloorKind::rough ? cfg.grain_size.diameter_max : 0;
}

}  // namespace

Bed pour_bed(const Config& cfg, const Progress& progress, SettleReport* report) {
  std::mt19937_64 rng(cfg.bed.seed);
  Grains g;
  if (cfg.domain.floor == FloorKind::rough) add_rough_floor(g, cfg, rng);
  std::uint64_t count = cfg.bed.count;
  const bool sine = cfg.bed.shape == BedShape::sine;
  if (sine) {
    // Carving to (surface - A) + A sin(k x) removes a mean layer of thickness A: pour it in excess.
    const real extra = 0.58 * cfg.bed.amplitude * cfg.domain.lx / mean_grain_volume(cfg.grain_size);
    count += static_cast<std::uint64_t>(std::llround(extra));
  }
  add_lattice(g, cfg, count, bed_floor_top(cfg), rng);
  SimParams params = make_sim_params(cfg, g);
  // Poured in the order of the lattice, unsorted, so that a seed pours the bed it poured before
  // spatial sorting existed (the run re-sorts it at its first step).
  params.sort_every = 0;
  // The full model settles the bed: the quiescent bed is an option of the run, and a bed poured
  // with it would keep the packing of the moment its grains were held.
  params.quiescent.enabled = false;
  Simulation sim(std::move(g), params);
  // Minimum settling time: the free fall of the top row, plus the same again to come to rest.
  const real top = sim.grains().z.empty() ? 0 : *std::max_element(sim.grains().z.begin(), sim.grains().z.end());
  const real min_time = 2 * std::sqrt(2 * top);
  if (report) *report = {};
  Bed poured = settled_or_throw(sim, cfg, min_time, progress, report);
  if (!sine) return poured;  // ids are 0..n-1 in storage order already
  const Grains& bed = poured.grains;
  // Carve: remove free grains above (surface - A) + A sin(k x), then relax again.
  const Profile prof = volume_fraction_profile(bed, cfg.domain.lx, 0.1, cfg.domain.height, true);
  const BedMeasure m = measure_bed(prof, bed_floor_top(cfg) + 1, 2);
  const real k = 2 * real(M_PI) * cfg.bed.wavenumber_mode / cfg.domain.lx;
  Grains carved;
  for (std::size_t i = 0; i < bed.size(); ++i) {
    const real cut = m.surface - cfg.bed.amplitude + cfg.bed.amplitude * std::sin(k * bed.x[i]);
    if (bed.fixed[i] || bed.z[i] <= cut)
      carved.add(2 * bed.radius[i], bed.x[i], bed.z[i], 0, 0, 0, bed.fixed[i] != 0);
  }
  Simulation relax(std::move(carved), sim.params());
  return settled_or_throw(relax, cfg, 1, progress, report);
}

Grains explicit_grains(const Config& cfg) {
  Grains g;
  std::mt19937_64 rng(cfg.bed.seed);
  if (cfg.bed.include_floor) add_rough_floor(g, cfg, rng);
  for (const ExplicitGrain& e : cfg.bed.grains) g.add(e.diameter, e.x, e.z, e.vx, e.vz, e.omega, e.fixed);
  return g;
}

Bed initial_bed(const Config& cfg, const Progress& progress, SettleReport* report) {
  switch (cfg.bed.source) {
    case BedSource::pour:
      return pour_bed(cfg, progress, report);
    case BedSource::grains:
      return {explicit_grains(cfg), {}};
    case BedSource::file: {
      BedFileInfo info;
      Bed bed;
      bed.grains = load_bed(cfg.bed.file, &info, &bed.springs);
      const Grains& g = bed.grains;
      if (std::fabs(info.lx - cfg.domain.lx) > 1e-9 * cfg.domain.lx)
        throw ConfigError(fmt::format("bed.file = \"{}\" was made for domain.lx = {}, but domain.lx = {}",
                                      cfg.bed.file, info.lx, cfg.domain.lx));
      for (std::size_t i = 0; i < g.size(); ++i)
        if (g.z[i] + g.radius[i] > cfg.domain.height)
          throw ConfigError(fmt::format("bed.file = \"{}\": grain {} reaches z = {}, above domain.height = {}",
                                        cfg.bed.file, g.id[i], g.z[i] + g.radius[i], cfg.domain.height));
      return bed;
    }
  }
  throw std::logic_error("unknown bed source");
}

}  // namespace ripples
