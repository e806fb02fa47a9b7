// Building the initial grains of a run: the rough floor, poured beds (flat or sinusoidal),
// explicit scenarios and saved beds.
#pragma once

#include <cstdint>
#include <functional>
#include <random>

#include "ripples/config/config.hpp"
#include "ripples/core/contact_springs.hpp"
#include "ripples/core/grains.hpp"

namespace ripples {

class Simulation;

// Mean volume pi <D^3> / 6 of a grain of the distribution [d^3].
real mean_grain_volume(const GrainSizeConfig& gs);

// A diameter drawn from the configured distribution.
real draw_diameter(const GrainSizeConfig& gs, std::mt19937_64& rng);

// One layer of fixed grains resting on z = 0, side by side along x with diameters from the
// distribution, their positions scaled so that the chain closes exactly over the period.
void add_rough_floor(Grains& g, const Config& cfg, std::mt19937_64& rng);

struct SettleReport {
  bool settled = false;
  real time = 0;              // simulated settling time [sqrt(d/g)]
  std::uint64_t steps = 0;
  real ke_per_grain = 0;      // final mean kinetic energy per free grain [m g d]
};

using Progress = std::function<void(const Simulation&)>;

// A bed: the grains and the contact history that holds them in place.
struct Bed {
  Grains grains;
  ContactSprings springs;
};

// Runs until the mean kinetic energy per free grain is below cfg.bed.ke_per_grain_tolerance
// (checked every 0.1 time units after a minimum of min_time), or cfg.bed.max_settle_time.
SettleReport settle(Simulation& sim, const Config& cfg, real min_time, const Progress& progress);

// Pours cfg.bed.count grains from a loose lattice onto the floor and relaxes them; for a sine bed
// it pours extra grains, carves the surface to Z(x) = A sin(k x) and relaxes again (the final
// count is then close to, not exactly, cfg.bed.count). Throws std::runtime_error if the bed does
// not settle within bed.max_settle_time.
Bed pour_bed(const Config& cfg, const Progress& progress, SettleReport* report);

// The grains of bed.source = "grains": the listed grains, plus the rough floor if asked.
Grains explicit_grains(const Config& cfg);

// The initial bed of a run for any bed.source.
Bed initial_bed(const Config& cfg, const Progress& progress, SettleReport* report);

}  // namespace ripples
