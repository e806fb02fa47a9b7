// The effective configuration of a run: every parameter, in simulation units (d, sqrt(d/g), m).
// Defaults are the built-in default case; docs/config.md documents every key.
#pragma once

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "ripples/core/real.hpp"
#include "ripples/physics/wind_numerics.hpp"

namespace ripples {

// Raised for any bad configuration; the CLI turns it into exit code 2.
struct ConfigError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

enum class FloorKind { rough, flat };
enum class BedSource { pour, file, grains };  // pour a new bed, load a saved one, list grains
enum class BedShape { flat, sine };
enum class WindPreset { none, earth, mars };
enum class DampingKind { fixed, restitution };

struct DomainConfig {
  real lx = 150;        // [d] periodic length along x (wind direction)
  real height = 1000;   // [d] reflecting top wall
  FloorKind floor = FloorKind::rough;
};

struct GrainSizeConfig {
  std::string distribution = "uniform";  // "uniform" or "mono"
  real diameter_min = 0.8;                // [d]
  real diameter_max = 1.2;                // [d]
};

struct ContactConfig {
  real kn = 5000;       // [m g/d] normal stiffness (DAC12)
  real gamma_n = 4.7;   // [m sqrt(g/d)] normal damping coefficient (DAC12), force = kn delta + gamma_n d(delta)/dt
  real kt = 5000.0 * 2 / 7;  // [m g/d] tangential stiffness
  real gamma_t = 4.7 / 2;    // [m sqrt(g/d)] tangential damping coefficient
  real mu = 0.5;              // Coulomb friction coefficient
  // "fixed": gamma_n and gamma_t for every pair (DAC12's; the restitution of a pair then depends on
  // its grains' masses, e = 0.81-0.90 over diameters 0.8-1.2 d). "restitution": each pair's damping
  // from its effective mass, for one restitution e of every binary impact (and gamma_t / gamma_n as
  // given): gamma_n = 2 zeta sqrt(kn m_eff), zeta the damping ratio of e (docs/model.md).
  DampingKind damping = DampingKind::fixed;
  // damping = "restitution": e; 0: that of two grains of diameter d under gamma_n (0.866 at the
  // defaults), so that the mean pair keeps its restitution.
  real restitution = 0;
};

// The damping ratio zeta = gamma_n / (2 sqrt(kn m_eff)) of every pair with damping = "restitution";
// 0 with "fixed".
real contact_damping_ratio(const ContactConfig& c);
// gamma_n of a pair of effective mass m_eff [m] (either damping).
real pair_gamma_n(const ContactConfig& c, real m_eff);

struct TimeConfig {
  real dt = 0;              // [sqrt(d/g)] 0 means automatic: dt = t_c / steps_per_contact
  real steps_per_contact = 30;
  real duration = 400;      // [sqrt(d/g)] simulated time of `ripples run` after the bed is ready
  // (400: from a bed at rest, q_s overshoots and swings until t ~ 180; docs/transport.md)
};

struct NeighborConfig {
  // [d] Verlet skin. 0.5 rather than LAMMPS' usual 0.2: in transport the fastest saltating grains
  // (tens of sqrt(g d) high up) force a rebuild every 3 steps at 0.2 and every 8 at 0.5 (the
  // coupled step 1.3x faster); the longer list costs a bed at rest 11-16 % (docs/performance.md).
  real skin = 0.5;
  // Per-grain skins (transport): 0 (or = skin) gives every grain the skin above. Above it, a grain
  // moving at speed v gets skin_i = clamp(2 v skin_time, skin, skin_max) at each build: long enough
  // for it to last skin_time, so the fast saltating grains, which have few neighbours, stop forcing
  // the whole bed's list to be rebuilt. A pair is listed within r_i + r_j + (skin_i + skin_j)/2.
  real skin_max = 0;   // [d]
  real skin_time = 0.05;  // [sqrt(d/g)]
  // Re-sort the grains by cell every this many steps (at the next neighbour build); 0: never.
  std::uint64_t sort_every = 1000;
};

// The quiescent bed (docs/config.md "[quiescent]"): grains deep in a bed at rest are held in place
// and skipped by the step until the bed above them thins, or their load changes.
struct QuiescentConfig {
  bool enabled = false;
  real hold_depth = 6;       // [d of packed bed] a grain at rest this deep may be held
  real wake_depth = 4;       // [d of packed bed] a held grain wakes when shallower
  real rest_distance = 0.01; // [d] at rest: moved less than this between two checks
  real rest_time = 2;        // [sqrt(d/g)] at rest at every check over this long before it is held
  real check_interval = 0.5; // [sqrt(d/g)] between two checks of depth and rest
  real wake_distance = 0.05; // [d] an awake grain that moved this far since the last check wakes the held grains it touches
  real wake_delay = 0.1;     // [sqrt(d/g)] the longest a held grain marked to wake waits for the next neighbour rebuild
  real wake_load = 5;        // the change of a held grain's load, in (|its reference load| + m g), that wakes it
  real column = 2;           // [d] width of the columns the depth is measured in
};

struct ExplicitGrain {
  real diameter = 1, x = 0, z = 0, vx = 0, vz = 0, omega = 0;
  bool fixed = false;
};

struct BedConfig {
  BedSource source = BedSource::pour;
  std::string file;                    // bed file to load (source = "file")
  std::uint64_t count = 2000;          // free grains poured (source = "pour")
  BedShape shape = BedShape::flat;
  real amplitude = 0;                  // [d] sine bed: Z(x) = amplitude sin(k x)
  int wavenumber_mode = 1;             // sine bed: k = 2 pi mode / lx
  real ke_per_grain_tolerance = 1e-6;  // [m g d] relax until mean kinetic energy per grain is below
  real max_settle_time = 200;          // [sqrt(d/g)] give up settling after this
  std::uint64_t seed = 1;
  // Explicit scenario (source = "grains"): inline [[bed.grain]] tables and/or a CSV file.
  std::vector<ExplicitGrain> grains;
  std::string csv;
  bool include_floor = false;  // explicit scenarios: add the rough floor layer too
};

// The wind (docs/model.md "Fluid"): control parameters and the numerics of the fluid column.
// (The coupling, the column and Z(x): WindNumerics, physics/wind_numerics.hpp.)
struct WindConfig : WindNumerics {
  bool enabled = true;
  WindPreset preset = WindPreset::none;  // earth / mars: density_ratio and reynolds from Table S1
  real density_ratio = 500;  // s = rho_p / rho_f
  real reynolds = 22;        // R = (d/nu) sqrt((s-1) g d)
  // The forcing: exactly one of these is > 0. u_star defaults to 6 only when neither shields
  // nor u_star_over_threshold is given.
  real u_star = 6;                 // [sqrt(g d)]
  real shields = 0;                // theta = rho_f u_*^2 / ((rho_p - rho_f) g d)
  real u_star_over_threshold = 0;  // u_* / u_th, with u_threshold
  real u_threshold = 0;            // [sqrt(g d)] u_th for u_star_over_threshold
  // threshold.toml of `ripples threshold`: sets u_threshold (checked against s and R); read once,
  // then emptied like bed.csv (the effective configuration holds the value).
  std::string threshold_file;
  real ramp_time = 0;              // [sqrt(d/g)] u_* grows linearly from 0 over this time
  // Spin-up: for the first spin_up_time the wind blows at spin_up_u_star, then at u_* (both 0:
  // none; both > 0 or both 0). A bed at rest does not start moving below the static threshold,
  // well above u_th: a stronger wind first sets saltation going, then the run's own wind takes over.
  real spin_up_u_star = 0;  // [sqrt(g d)]
  real spin_up_time = 0;    // [sqrt(d/g)]
  real bed_volume_fraction = 0;    // phi_b; 0: measured on the initial bed
};

struct OutputConfig {
  std::string dir = "out";          // output folder
  real timeseries_interval = 0.1;   // [sqrt(d/g)]
  real snapshot_interval = 5;       // [sqrt(d/g)], 0 disables snapshots
  real progress_interval = 5;       // [s of wall time] between progress lines, 0 disables
  std::vector<std::uint64_t> track;  // ids of grains whose trajectories are recorded
  real track_interval = 0.01;       // [sqrt(d/g)]
  real profile_interval = 1;         // [sqrt(d/g)] fluid and grain profiles, Z(x, t); 0 disables
  real average_start = 200;          // [sqrt(d/g)] time-averaged profiles from this time on (past the start-up)
  real checkpoint_interval = 10;     // [sqrt(d/g)] simulated time between checkpoints; 0: none by time
  real checkpoint_wall_interval = 600;  // [s of wall time] between checkpoints; 0: none by wall time
};

// Transport diagnostics (docs/model.md "What users measure"), recorded when the wind blows.
// Heights are absolute (horizontal control volumes); hop levels are offsets from the initial bed
// surface, and the analysis picks the level at the maximum of phi(z) as the bed (docs/transport.md).
struct DiagnosticsConfig {
  bool enabled = true;
  std::uint64_t every = 5;          // DEM steps between two samples (crossings, profiles)
  std::uint64_t volume_every = 5;   // samples between two samples of the volume fraction profile
  real dz = 0.25;                   // [d] bin height of the profiles phi(z), volume fraction, P_coll
  real level_min = -3;              // [d] lowest hop level, from the initial bed surface
  real level_max = 12;              // [d] highest hop level
  real level_step = 0.5;            // [d] spacing of the hop levels
  real upper_altitude = 5;          // [d] above the bed: the upper-layer hop distribution psi_s
  real reptation_height = 3;        // [d] hops lower than this are reptation, higher saltation
  real collision_speed = 0.1;       // [sqrt(g d)] approach speed above which a new contact is a collision
  real block_time = 5;              // [sqrt(d/g)] length of the blocks for averages and error bars
  real x_bin = 2;                   // [d] bin width of the profiles along x (erosion, deposition, flux)
};

// Numerical faults (docs/restart.md): checked while a run goes; a fault stops it with exit code 3.
struct ChecksConfig {
  std::uint64_t interval = 100;  // DEM steps between two scans of the grains (NaN/Inf, domain, count, volume)
  real max_overlap = 0.6;       // [d] largest overlap of two grains (or a grain and the wall), checked every step
};

struct Config {
  DomainConfig domain;
  GrainSizeConfig grain_size;
  ContactConfig contact;
  TimeConfig time;
  NeighborConfig neighbor;
  QuiescentConfig quiescent;
  BedConfig bed;
  WindConfig wind;
  OutputConfig output;
  DiagnosticsConfig diagnostics;
  ChecksConfig checks;
};

// Parses a TOML document. Throws ConfigError naming the key, the value and what is allowed for
// an unknown key, a wrong type, a value out of range or a contradiction. `origin` names the source
// in messages (a file name). Relative paths in the config (bed.file, bed.csv) are resolved against
// base_dir.
Config parse_config(const std::string& toml_text, const std::string& origin,
                    const std::string& base_dir = ".");
Config load_config_file(const std::string& path);  // throws ConfigError if unreadable

// Checks the cross-parameter contradictions (box too small for its grains, and so on).
void validate(const Config& cfg);

// A given time.dt longer than contact_time (the shortest binary contact, of the grains named by
// `of`) is a ConfigError: a contact would not last one step.
void check_time_step(const Config& cfg, real contact_time, std::string_view of);

// The full effective configuration as TOML text that parse_config reads back to the same Config.
std::string to_toml(const Config& cfg);

}  // namespace ripples
