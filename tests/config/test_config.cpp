// Tests of the configuration reader, checker and writer (src/ripples/config, docs/config.md).
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iomanip>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "ripples/config/config.hpp"

namespace ripples {
namespace {

namespace fs = std::filesystem;

const std::string kData = RIPPLES_TEST_DATA_DIR "/config";
const std::string kDocs = RIPPLES_TEST_DATA_DIR "/../../docs/config.md";

// Every key the configuration has, as to_toml must print it (the grain keys apart).
const std::vector<std::string> kAllKeys = {"domain.lx",
                                           "domain.height",
                                           "domain.floor",
                                           "grain_size.distribution",
                                           "grain_size.diameter_min",
                                           "grain_size.diameter_max",
                                           "contact.kn",
                                           "contact.gamma_n",
                                           "contact.kt",
                                           "contact.gamma_t",
                                           "contact.mu",
                                           "contact.damping",
                                           "contact.restitution",
                                           "time.dt",
                                           "time.steps_per_contact",
                                           "time.duration",
                                           "neighbor.skin",
                                           "neighbor.skin_max",
                                           "neighbor.skin_time",
                                           "neighbor.sort_every",
                                           "quiescent.enabled",
                                           "quiescent.hold_depth",
                                           "quiescent.wake_depth",
                                           "quiescent.rest_distance",
                                           "quiescent.rest_time",
                                           "quiescent.check_interval",
                                           "quiescent.wake_distance",
                                           "quiescent.wake_delay",
                                           "quiescent.wake_load",
                                           "quiescent.column",
                                           "bed.source",
                                           "bed.file",
                                           "bed.count",
                                           "bed.shape",
                                           "bed.amplitude",
                                           "bed.wavenumber_mode",
                                           "bed.ke_per_grain_tolerance",
                                           "bed.max_settle_time",
                                           "bed.seed",
                                           "bed.csv",
                                           "bed.include_floor",
                                           "wind.enabled",
                                           "wind.preset",
                                           "wind.density_ratio",
                                           "wind.reynolds",
                                           "wind.u_star",
                                           "wind.shields",
                                           "wind.u_star_over_threshold",
                                           "wind.u_threshold",
                                           "wind.ramp_time",
                                           "wind.spin_up_u_star",
                                           "wind.spin_up_time",
                                           "wind.solve_every",
                                           "wind.averaging_time",
                                           "wind.column_depth",
                                           "wind.dz",
                                           "wind.z_uniform",
                                           "wind.stretch",
                                           "wind.kappa",
                                           "wind.mixing_length_rc",
                                           "wind.mixing_length_seed",
                                           "wind.bed_following",
                                           "wind.bed_dx",
                                           "wind.bed_volume_fraction",
                                           "output.dir",
                                           "output.timeseries_interval",
                                           "output.snapshot_interval",
                                           "output.progress_interval",
                                           "output.track",
                                           "output.track_interval",
                                           "output.profile_interval",
                                           "output.average_start",
                                           "wind.threshold_file",
                                           "output.checkpoint_interval",
                                           "output.checkpoint_wall_interval",
                                           "checks.interval",
                                           "checks.max_overlap",
                                           "diagnostics.enabled",
                                           "diagnostics.every",
                                           "diagnostics.volume_every",
                                           "diagnostics.dz",
                                           "diagnostics.level_min",
                                           "diagnostics.level_max",
                                           "diagnostics.level_step",
                                           "diagnostics.upper_altitude",
                                           "diagnostics.reptation_height",
                                           "diagnostics.collision_speed",
                                           "diagnostics.block_time",
                                           "diagnostics.x_bin"};
const std::vector<std::string> kGrainKeys = {"diameter", "x", "z", "vx", "vz", "omega", "fixed"};

Config parse(const std::string& text) {
  return parse_config(text, "case.toml", kData);
}

std::string read_file(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// A file in a fresh temporary folder; returns its path.
std::string write_temp(const std::string& name, const std::string& text) {
  const fs::path dir = fs::path(::testing::TempDir()) / "ripples_test_config";
  fs::create_directories(dir);
  const fs::path path = dir / name;
  std::ofstream(path) << text;
  return path.string();
}

// The message of the ConfigError that `action` throws; a test failure if it throws none.
std::string error_of(const std::function<void()>& action) {
  try {
    action();
  } catch (const ConfigError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no ConfigError was thrown";
  return "";
}

void expect_contains(const std::string& message, const std::vector<std::string>& fragments) {
  for (const std::string& fragment : fragments) {
    EXPECT_NE(message.find(fragment), std::string::npos)
        << "message: " << message << "\nlacks: " << fragment;
  }
}

void expect_same(const ExplicitGrain& a, const ExplicitGrain& b) {
  EXPECT_EQ(a.diameter, b.diameter);
  EXPECT_EQ(a.x, b.x);
  EXPECT_EQ(a.z, b.z);
  EXPECT_EQ(a.vx, b.vx);
  EXPECT_EQ(a.vz, b.vz);
  EXPECT_EQ(a.omega, b.omega);
  EXPECT_EQ(a.fixed, b.fixed);
}

// Config has no operator== (config.hpp): compare every field.
void expect_same(const Config& a, const Config& b) {
  EXPECT_EQ(a.domain.lx, b.domain.lx);
  EXPECT_EQ(a.domain.height, b.domain.height);
  EXPECT_EQ(a.domain.floor, b.domain.floor);
  EXPECT_EQ(a.grain_size.distribution, b.grain_size.distribution);
  EXPECT_EQ(a.grain_size.diameter_min, b.grain_size.diameter_min);
  EXPECT_EQ(a.grain_size.diameter_max, b.grain_size.diameter_max);
  EXPECT_EQ(a.contact.kn, b.contact.kn);
  EXPECT_EQ(a.contact.gamma_n, b.contact.gamma_n);
  EXPECT_EQ(a.contact.kt, b.contact.kt);
  EXPECT_EQ(a.contact.gamma_t, b.contact.gamma_t);
  EXPECT_EQ(a.contact.mu, b.contact.mu);
  EXPECT_EQ(a.time.dt, b.time.dt);
  EXPECT_EQ(a.time.steps_per_contact, b.time.steps_per_contact);
  EXPECT_EQ(a.time.duration, b.time.duration);
  EXPECT_EQ(a.neighbor.skin, b.neighbor.skin);
  EXPECT_EQ(a.neighbor.skin_max, b.neighbor.skin_max);
  EXPECT_EQ(a.neighbor.skin_time, b.neighbor.skin_time);
  EXPECT_EQ(a.neighbor.sort_every, b.neighbor.sort_every);
  EXPECT_EQ(a.bed.source, b.bed.source);
  EXPECT_EQ(a.bed.file, b.bed.file);
  EXPECT_EQ(a.bed.count, b.bed.count);
  EXPECT_EQ(a.bed.shape, b.bed.shape);
  EXPECT_EQ(a.bed.amplitude, b.bed.amplitude);
  EXPECT_EQ(a.bed.wavenumber_mode, b.bed.wavenumber_mode);
  EXPECT_EQ(a.bed.ke_per_grain_tolerance, b.bed.ke_per_grain_tolerance);
  EXPECT_EQ(a.bed.max_settle_time, b.bed.max_settle_time);
  EXPECT_EQ(a.bed.seed, b.bed.seed);
  ASSERT_EQ(a.bed.grains.size(), b.bed.grains.size());
  for (std::size_t i = 0; i < a.bed.grains.size(); ++i)
    expect_same(a.bed.grains[i], b.bed.grains[i]);
  EXPECT_EQ(a.bed.csv, b.bed.csv);
  EXPECT_EQ(a.bed.include_floor, b.bed.include_floor);
  EXPECT_EQ(a.wind.enabled, b.wind.enabled);
  EXPECT_EQ(a.wind.preset, b.wind.preset);
  EXPECT_EQ(a.wind.density_ratio, b.wind.density_ratio);
  EXPECT_EQ(a.wind.reynolds, b.wind.reynolds);
  EXPECT_EQ(a.wind.u_star, b.wind.u_star);
  EXPECT_EQ(a.wind.shields, b.wind.shields);
  EXPECT_EQ(a.wind.u_star_over_threshold, b.wind.u_star_over_threshold);
  EXPECT_EQ(a.wind.u_threshold, b.wind.u_threshold);
  EXPECT_EQ(a.wind.ramp_time, b.wind.ramp_time);
  EXPECT_EQ(a.wind.spin_up_u_star, b.wind.spin_up_u_star);
  EXPECT_EQ(a.wind.spin_up_time, b.wind.spin_up_time);
  EXPECT_EQ(a.wind.solve_every, b.wind.solve_every);
  EXPECT_EQ(a.wind.averaging_time, b.wind.averaging_time);
  EXPECT_EQ(a.wind.dz, b.wind.dz);
  EXPECT_EQ(a.wind.z_uniform, b.wind.z_uniform);
  EXPECT_EQ(a.wind.column_depth, b.wind.column_depth);
  EXPECT_EQ(a.wind.stretch, b.wind.stretch);
  EXPECT_EQ(a.wind.kappa, b.wind.kappa);
  EXPECT_EQ(a.wind.mixing_length_rc, b.wind.mixing_length_rc);
  EXPECT_EQ(a.wind.mixing_length_seed, b.wind.mixing_length_seed);
  EXPECT_EQ(a.wind.bed_following, b.wind.bed_following);
  EXPECT_EQ(a.wind.bed_dx, b.wind.bed_dx);
  EXPECT_EQ(a.wind.bed_volume_fraction, b.wind.bed_volume_fraction);
  EXPECT_EQ(a.output.dir, b.output.dir);
  EXPECT_EQ(a.output.timeseries_interval, b.output.timeseries_interval);
  EXPECT_EQ(a.output.snapshot_interval, b.output.snapshot_interval);
  EXPECT_EQ(a.output.progress_interval, b.output.progress_interval);
  EXPECT_EQ(a.output.track, b.output.track);
  EXPECT_EQ(a.output.track_interval, b.output.track_interval);
  EXPECT_EQ(a.output.profile_interval, b.output.profile_interval);
  EXPECT_EQ(a.output.average_start, b.output.average_start);
  EXPECT_EQ(a.output.checkpoint_interval, b.output.checkpoint_interval);
  EXPECT_EQ(a.output.checkpoint_wall_interval, b.output.checkpoint_wall_interval);
  EXPECT_EQ(a.checks.interval, b.checks.interval);
  EXPECT_EQ(a.checks.max_overlap, b.checks.max_overlap);
  EXPECT_EQ(a.diagnostics.enabled, b.diagnostics.enabled);
  EXPECT_EQ(a.diagnostics.every, b.diagnostics.every);
  EXPECT_EQ(a.diagnostics.dz, b.diagnostics.dz);
  EXPECT_EQ(a.diagnostics.level_min, b.diagnostics.level_min);
  EXPECT_EQ(a.diagnostics.level_max, b.diagnostics.level_max);
  EXPECT_EQ(a.diagnostics.level_step, b.diagnostics.level_step);
  EXPECT_EQ(a.diagnostics.upper_altitude, b.diagnostics.upper_altitude);
  EXPECT_EQ(a.diagnostics.reptation_height, b.diagnostics.reptation_height);
  EXPECT_EQ(a.diagnostics.collision_speed, b.diagnostics.collision_speed);
  EXPECT_EQ(a.diagnostics.block_time, b.diagnostics.block_time);
  EXPECT_EQ(a.diagnostics.x_bin, b.diagnostics.x_bin);
}

// "section.key" -> value text of the key lines of a to_toml output, outside [[bed.grain]].
std::map<std::string, std::string> key_values(const std::string& toml) {
  std::map<std::string, std::string> values;
  std::istringstream in(toml);
  std::string line;
  std::string section;
  while (std::getline(in, line)) {
    if (line.rfind("[", 0) == 0) section = line;
    const auto eq = line.find(" = ");
    if (line.empty() || line[0] == '#' || eq == std::string::npos || section.rfind("[[", 0) == 0) {
      continue;
    }
    values[section.substr(1, section.size() - 2) + "." + line.substr(0, eq)] = line.substr(eq + 3);
  }
  return values;
}

// A valid configuration in which every key differs from its default (bed.csv apart: a parsed
// configuration never keeps it, its grains are in bed.grains), with values that need all 17
// digits to round-trip.
Config every_key_changed() {
  Config c;
  c.domain = {200.0 / 3, 400.5, FloorKind::flat};
  c.grain_size = {"mono", 1.1, 1.1};
  c.contact = {4321.123456789012, 3.3, 1000.0 / 7, 0.1 + 0.2, 0.45, DampingKind::restitution, 0.75};
  c.time = {1e-3, 40, 12.5};
  c.neighbor.skin = 0.3;
  c.neighbor.skin_max = 1.75;
  c.neighbor.skin_time = 0.0625;
  c.neighbor.sort_every = 250;
  c.quiescent.enabled = true;
  c.quiescent.hold_depth = 8;
  c.quiescent.wake_depth = 5;
  c.quiescent.rest_distance = 0.02;
  c.quiescent.rest_time = 3;
  c.quiescent.check_interval = 0.25;
  c.quiescent.wake_distance = 0.1;
  c.quiescent.wake_delay = 0.2;
  c.quiescent.wake_load = 2;
  c.quiescent.column = 3;
  c.bed.source = BedSource::grains;
  c.bed.file = "/data/beds/bed \"7\".h5";
  c.bed.count = 17;
  c.bed.shape = BedShape::sine;
  c.bed.amplitude = 0.25;
  c.bed.wavenumber_mode = 3;
  c.bed.ke_per_grain_tolerance = 2.5e-7;
  c.bed.max_settle_time = 150;
  c.bed.seed = 9007199254740993;  // 2^53 + 1: not a double
  c.bed.grains = {{1.05, 10, 0.6, 0.1, -0.2, 0.3, true}, {0.9, 11.5, 2.0, 1e-9, 0, -4, false}};
  c.bed.include_floor = true;
  c.output.dir = "results/run 1";
  c.output.timeseries_interval = 0.05;
  c.output.snapshot_interval = 2.5;
  c.output.progress_interval = 0;
  c.output.track = {3, 1, 2};
  c.output.track_interval = 0.02;
  c.output.profile_interval = 0.25;
  c.output.average_start = 30;
  c.diagnostics = {false, 7, 3, 0.3, -2.5, 10.5, 0.25, 6, 2.5, 0.2, 3, 1.5};
  c.output.checkpoint_interval = 2.5;
  c.output.checkpoint_wall_interval = 30;
  c.checks = {50, 0.4};
  // The wind is off, so that all three forcings (and u_threshold) may differ from their defaults
  // at once; a preset fixes density_ratio and reynolds to its own values.
  const WindConfig earth = parse("[wind]\npreset = \"earth\"\n").wind;
  c.wind.enabled = false;
  c.wind.preset = WindPreset::earth;
  c.wind.density_ratio = earth.density_ratio;
  c.wind.reynolds = earth.reynolds;
  c.wind.u_star = 4.5;
  c.wind.shields = 0.1 + 0.2;
  c.wind.u_star_over_threshold = 2.0 / 3;
  c.wind.u_threshold = 1.7;
  c.wind.ramp_time = 12.5;
  c.wind.spin_up_u_star = 7.25;
  c.wind.spin_up_time = 33.5;
  c.wind.solve_every = 7;
  c.wind.averaging_time = 0.5;
  c.wind.dz = 0.05;
  c.wind.z_uniform = 40;
  c.wind.column_depth = 2.5;
  c.wind.stretch = 1.05;
  c.wind.kappa = 0.41;
  c.wind.mixing_length_rc = 7.5;
  c.wind.mixing_length_seed = 1e-8;
  c.wind.bed_following = false;
  c.wind.bed_dx = 1.5;
  c.wind.bed_volume_fraction = 0.58;
  return c;
}

// ---- Defaults and derived defaults ----------------------------------------------------------

TEST(ConfigDefaults, EmptyDocumentGivesTheStructDefaults) {
  expect_same(parse(""), Config{});
}

TEST(ConfigDefaults, AreTheDocumentedDefaultCase) {
  const Config c = parse("");
  EXPECT_EQ(c.domain.lx, 150);
  EXPECT_EQ(c.domain.floor, FloorKind::rough);
  EXPECT_EQ(c.contact.kn, 5000);
  EXPECT_EQ(c.contact.gamma_n, 4.7);
  EXPECT_DOUBLE_EQ(c.contact.kt, 5000.0 * 2 / 7);
  EXPECT_DOUBLE_EQ(c.contact.gamma_t, 4.7 / 2);
  EXPECT_EQ(c.bed.source, BedSource::pour);
  EXPECT_EQ(c.bed.count, 2000u);
  EXPECT_TRUE(c.bed.grains.empty());
  EXPECT_NO_THROW(validate(Config{}));
}

TEST(ConfigDefaults, TangentialContactFollowsTheGivenNormalValues) {
  const Config c = parse("[contact]\nkn = 700\ngamma_n = 3\n");
  EXPECT_EQ(c.contact.kt, 200);
  EXPECT_EQ(c.contact.gamma_t, 1.5);
}

TEST(ConfigDefaults, ExplicitTangentialValuesWin) {
  const Config c = parse("[contact]\nkn = 700\ngamma_n = 3\nkt = 100\ngamma_t = 0\n");
  EXPECT_EQ(c.contact.kt, 100);
  EXPECT_EQ(c.contact.gamma_t, 0);
}

TEST(ConfigDefaults, IntegerIsAcceptedForAReal) {
  const Config c = parse("[domain]\nlx = 300\n[time]\nsteps_per_contact = 50\n");
  EXPECT_EQ(c.domain.lx, 300.0);
  EXPECT_EQ(c.time.steps_per_contact, 50.0);
}

TEST(ConfigDefaults, RelativeBedFileIsResolvedAgainstBaseDir) {
  const Config c = parse_config("[bed]\nsource = \"file\"\nfile = \"beds/../bed.h5\"\n",
                                "case.toml", "/some/where");
  EXPECT_EQ(c.bed.file, "/some/where/bed.h5");
  EXPECT_EQ(parse("[bed]\nfile = \"/abs/bed.h5\"\n").bed.file, "/abs/bed.h5");
}

// ---- The wind ---------------------------------------------------------------------------------

// Table S1 of Duran, Claudin & Andreotti (PNAS 2014), the middle of its ranges (Earth d 165-185
// um; Mars d 100-200 um, rho_f 1.5e-2 to 2.2e-2 kg/m^3), in SI units. The control parameters are
// computed here independently of physics/presets.hpp.
struct TableS1 {
  double g, rho_f, nu, d, rho_p;
  double s() const { return rho_p / rho_f; }
  double R() const { return d / nu * std::sqrt((s() - 1) * g * d); }
};
constexpr TableS1 kEarthS1{9.8, 1.2, 1.5e-5, 175e-6, 2650};
constexpr TableS1 kMarsS1{3.7, 1.85e-2, 6.3e-4, 150e-6, 3000};

// A number written with all the digits of the double.
std::string digits(double x) {
  std::ostringstream text;
  text << std::setprecision(17) << x;
  return text.str();
}

TEST(ConfigWind, DefaultForcingIsUStar6) {
  for (const std::string& text : {std::string(""), std::string("[wind]\nramp_time = 5\n")}) {
    const Config c = parse(text);
    EXPECT_EQ(c.wind.u_star, 6) << text;
    EXPECT_EQ(c.wind.shields, 0) << text;
    EXPECT_EQ(c.wind.u_star_over_threshold, 0) << text;
  }
}

TEST(ConfigWind, UStarDefaultIsDroppedWhenShieldsIsGiven) {
  const Config c = parse("[wind]\nshields = 0.08\n");
  EXPECT_EQ(c.wind.u_star, 0);
  EXPECT_EQ(c.wind.shields, 0.08);
  EXPECT_NO_THROW(validate(c));
  expect_same(parse(to_toml(c)), c);
}

TEST(ConfigWind, UStarDefaultIsDroppedWhenUStarOverThresholdIsGiven) {
  const Config c = parse("[wind]\nu_star_over_threshold = 2.5\nu_threshold = 1.2\n");
  EXPECT_EQ(c.wind.u_star, 0);
  EXPECT_EQ(c.wind.u_star_over_threshold, 2.5);
  EXPECT_EQ(c.wind.u_threshold, 1.2);
  EXPECT_NO_THROW(validate(c));
  expect_same(parse(to_toml(c)), c);
}

TEST(ConfigWind, ExplicitUStarAndShieldsIsAnErrorNamingBoth) {
  const std::string message = error_of([] { parse("[wind]\nu_star = 3\nshields = 0.1\n"); });
  expect_contains(message, {"case.toml: ", "exactly one of", "wind.u_star", "wind.shields",
                            "u_star = 3", "shields = 0.1"});
}

TEST(ConfigWind, ShieldsAndUStarOverThresholdIsAnErrorNamingBoth) {
  // Neither is u_star, so u_star's default is dropped and the two given ones clash.
  const std::string message = error_of([] {
    parse("[wind]\nshields = 0.1\nu_star_over_threshold = 2\nu_threshold = 1\n");
  });
  expect_contains(message, {"exactly one of", "wind.shields", "wind.u_star_over_threshold",
                            "u_star = 0", "shields = 0.1", "u_star_over_threshold = 2"});
}

TEST(ConfigWind, NoForcingIsAnError) {
  expect_contains(error_of([] { parse("[wind]\nu_star = 0\n"); }),
                  {"exactly one of", "wind.u_star", "u_star = 0"});
}

TEST(ConfigWind, UStarOverThresholdNeedsUThreshold) {
  expect_contains(error_of([] { parse("[wind]\nu_star_over_threshold = 1.5\n"); }),
                  {"case.toml: ", "wind.u_star_over_threshold = 1.5 needs wind.u_threshold > 0",
                   "(got 0)"});
}

TEST(ConfigWind, DisabledWindAcceptsAnyForcing) {
  const Config all = parse(
      "[wind]\nenabled = false\nu_star = 3\nshields = 0.1\nu_star_over_threshold = 2\n");
  EXPECT_FALSE(all.wind.enabled);
  EXPECT_EQ(all.wind.u_star, 3);
  EXPECT_EQ(all.wind.shields, 0.1);
  EXPECT_EQ(all.wind.u_star_over_threshold, 2);
  EXPECT_NO_THROW(parse("[wind]\nenabled = false\nu_star = 0\n"));
  EXPECT_NO_THROW(parse("[wind]\nenabled = false\nu_star_over_threshold = 2\n"));
  Config built;
  built.wind.enabled = false;
  built.wind.shields = 0.2;  // u_star keeps its 6
  EXPECT_NO_THROW(validate(built));
  built.wind.enabled = true;
  expect_contains(error_of([&] { validate(built); }), {"exactly one of"});
}

TEST(ConfigWind, TableS1GivesThePaperControlParameters) {
  // The independent computation itself: docs/model.md quotes s ~ 2200 and R ~ 22 for Earth.
  EXPECT_NEAR(kEarthS1.s(), 2208.33, 0.01);
  EXPECT_NEAR(kEarthS1.R(), 22.70, 0.01);
  EXPECT_NEAR(kMarsS1.s(), 162162.16, 0.01);
  EXPECT_NEAR(kMarsS1.R(), 2.259, 0.001);
}

TEST(ConfigWind, EarthPresetSetsDensityRatioAndReynolds) {
  const Config c = parse("[wind]\npreset = \"earth\"\n");
  EXPECT_EQ(c.wind.preset, WindPreset::earth);
  EXPECT_NEAR(c.wind.density_ratio, kEarthS1.s(), 1e-12 * kEarthS1.s());
  EXPECT_NEAR(c.wind.reynolds, kEarthS1.R(), 1e-12 * kEarthS1.R());
  EXPECT_EQ(c.wind.u_star, 6);  // the forcing is not part of the preset
}

TEST(ConfigWind, MarsPresetSetsDensityRatioAndReynolds) {
  const Config c = parse("[wind]\npreset = \"mars\"\n");
  EXPECT_EQ(c.wind.preset, WindPreset::mars);
  EXPECT_NEAR(c.wind.density_ratio, kMarsS1.s(), 1e-12 * kMarsS1.s());
  EXPECT_NEAR(c.wind.reynolds, kMarsS1.R(), 1e-12 * kMarsS1.R());
}

TEST(ConfigWind, NoPresetKeepsTheGivenValues) {
  const Config c = parse("[wind]\npreset = \"none\"\ndensity_ratio = 1000\nreynolds = 11\n");
  EXPECT_EQ(c.wind.density_ratio, 1000);
  EXPECT_EQ(c.wind.reynolds, 11);
}

TEST(ConfigWind, ExplicitValueThatContradictsThePresetIsAnError) {
  expect_contains(
      error_of([] { parse("[wind]\npreset = \"earth\"\ndensity_ratio = 2208\n"); }),
      {"case.toml: ", "wind.density_ratio = 2208 contradicts wind.preset = \"earth\"", "2208.33"});
  expect_contains(error_of([] { parse("[wind]\npreset = \"mars\"\nreynolds = 22\n"); }),
                  {"case.toml: ", "wind.reynolds = 22 contradicts wind.preset = \"mars\"", "2.25"});
  // The default density_ratio, written out, is no exception.
  expect_contains(
      error_of([] { parse("[wind]\npreset = \"earth\"\ndensity_ratio = 500\n"); }),
      {"wind.density_ratio = 500 contradicts"});
}

TEST(ConfigWind, ExplicitValueEqualToThePresetIsAccepted) {
  const Config c = parse("[wind]\npreset = \"earth\"\ndensity_ratio = " + digits(kEarthS1.s()) +
                         "\nreynolds = " + digits(kEarthS1.R()) + "\n");
  const Config preset = parse("[wind]\npreset = \"earth\"\n");
  EXPECT_EQ(c.wind.density_ratio, preset.wind.density_ratio);
  EXPECT_EQ(c.wind.reynolds, preset.wind.reynolds);
  EXPECT_NO_THROW(parse("[wind]\npreset = \"mars\"\nreynolds = " + digits(kMarsS1.R()) + "\n"));
}

// Known bugs of config.cpp, reported, not yet fixed there: enable these once they are.
// derive_wind_defaults compares with `fabs(value - preset) > tol`, which is false for NaN, so an
// explicit nan is silently replaced by the preset's value.
TEST(ConfigWind, NanThatContradictsThePresetIsAnError) {
  expect_contains(error_of([] { parse("[wind]\npreset = \"earth\"\ndensity_ratio = nan\n"); }),
                  {"wind.density_ratio"});
  expect_contains(error_of([] { parse("[wind]\npreset = \"mars\"\nreynolds = nan\n"); }),
                  {"wind.reynolds"});
}

// validate does not check a built Config against its preset, so it accepts one whose to_toml
// parse_config then rejects.
TEST(ConfigWind, ValidateChecksThePresetOfABuiltConfig) {
  Config c;
  c.wind.preset = WindPreset::earth;  // density_ratio and reynolds keep 500 and 22
  expect_contains(error_of([&] { validate(c); }),
                  {"wind.density_ratio = 500 contradicts wind.preset = \"earth\""});
  c.wind = parse("[wind]\npreset = \"earth\"\n").wind;
  EXPECT_NO_THROW(validate(c));
}

TEST(ConfigWind, PresetConfigRoundTrips) {
  for (const std::string preset : {"earth", "mars"}) {
    const Config c = parse("[wind]\npreset = \"" + preset + "\"\nshields = 0.05\n");
    const std::string text = to_toml(c);
    EXPECT_NE(text.find("preset = \"" + preset + "\"\n"), std::string::npos) << text;
    expect_same(parse(text), c);
  }
}

// ---- to_toml ----------------------------------------------------------------------------------

TEST(ConfigToToml, PrintsEveryKeyWithAUnitComment) {
  const std::string text = to_toml(Config{});
  const auto values = key_values(text);
  for (const std::string& key : kAllKeys) EXPECT_EQ(values.count(key), 1u) << key;
  EXPECT_EQ(values.size(), kAllKeys.size());
  std::istringstream in(text);
  std::string previous;
  for (std::string line; std::getline(in, line); previous = line) {
    if (!line.empty() && line[0] != '#' && line.find(" = ") != std::string::npos) {
      EXPECT_EQ(previous.rfind("# [", 0), 0u) << "no unit comment above: " << line;
    }
  }
}

TEST(ConfigToToml, TestConfigChangesEveryKey) {
  const auto defaults = key_values(to_toml(Config{}));
  const auto changed = key_values(to_toml(every_key_changed()));
  for (const std::string& key : kAllKeys) {
    if (key != "bed.csv" && key != "wind.threshold_file") {  // read once, then emptied
      EXPECT_NE(defaults.at(key), changed.at(key)) << key;
    }
  }
  const ExplicitGrain default_grain;
  const Config changed_config = every_key_changed();  // named: a reference into a temporary dangles
  const ExplicitGrain& g = changed_config.bed.grains[0];
  EXPECT_NE(g.diameter, default_grain.diameter);
  EXPECT_NE(g.x, default_grain.x);
  EXPECT_NE(g.z, default_grain.z);
  EXPECT_NE(g.vx, default_grain.vx);
  EXPECT_NE(g.vz, default_grain.vz);
  EXPECT_NE(g.omega, default_grain.omega);
  EXPECT_NE(g.fixed, default_grain.fixed);
}

TEST(ConfigToToml, RoundTripsAConfigWithEveryKeyChanged) {
  const Config c = every_key_changed();
  ASSERT_NO_THROW(validate(c));
  expect_same(parse(to_toml(c)), c);
}

TEST(ConfigToToml, RoundTripsTheDefaults) {
  expect_same(parse(to_toml(Config{})), Config{});
}

TEST(ConfigToToml, WritesCsvGrainsAsTablesAndEmptiesCsv) {
  const Config c = load_config_file(kData + "/case_with_csv.toml");
  const std::string text = to_toml(c);
  EXPECT_NE(text.find("csv = \"\"\n"), std::string::npos);
  EXPECT_EQ(text.find("grains.csv"), std::string::npos);
  std::size_t tables = 0;
  for (auto at = text.find("\n[[bed.grain]]\n"); at != std::string::npos;
       at = text.find("\n[[bed.grain]]\n", at + 1)) {
    ++tables;
  }
  EXPECT_EQ(tables, 4u);
  // Read back from anywhere (absolute paths), without reading the CSV again.
  expect_same(parse_config(text, "effective.toml", "/elsewhere"), c);
}

// ---- CSV grains -------------------------------------------------------------------------------

TEST(ConfigCsv, AppendsCsvRowsAfterInlineGrains) {
  const Config c = load_config_file(kData + "/case_with_csv.toml");
  ASSERT_EQ(c.bed.grains.size(), 4u);
  expect_same(c.bed.grains[0], {1, 30, 10, 2.5, 0, 0, false});
  expect_same(c.bed.grains[1], {1, 10, 0.5, 0, 0, 0, true});
  expect_same(c.bed.grains[2], {1.2, 12.5, 0.6, 0, 0, 0, false});
  expect_same(c.bed.grains[3], {0.9, 20, 3, 0, 0, 0, false});
  EXPECT_EQ(c.bed.csv, "");
  EXPECT_EQ(c.bed.file, fs::absolute(kData + "/saved/bed.h5").lexically_normal().string());
}

TEST(ConfigCsv, ReadsEveryColumnAndWindowsLineEnds) {
  const std::string csv = write_temp(
      "all_columns.csv", "diameter,x,z,vx,vz,omega,fixed\r\n1.1, 5, 2, -1.5, 2e-3, 7, true\r\n");
  const Config c = parse("[bed]\nsource = \"grains\"\ncsv = \"" + csv + "\"\n");
  ASSERT_EQ(c.bed.grains.size(), 1u);
  expect_same(c.bed.grains[0], {1.1, 5, 2, -1.5, 2e-3, 7, true});
}

// A CSV file with `text`, read through bed.csv; the message of the error.
std::string csv_error(const std::string& name, const std::string& text) {
  const std::string csv = write_temp(name, text);
  return error_of([&] { parse("[bed]\nsource = \"grains\"\ncsv = \"" + csv + "\"\n"); });
}

TEST(ConfigCsv, MissingFileNamesKeyAndPath) {
  const std::string message =
      error_of([] { parse("[bed]\nsource = \"grains\"\ncsv = \"no_such.csv\"\n"); });
  expect_contains(
      message, {"case.toml", "bed.csv = \"no_such.csv\"", kData + "/no_such.csv", "no such file"});
}

TEST(ConfigCsv, BadNumberNamesFileLineAndValue) {
  expect_contains(csv_error("bad_number.csv", "diameter,x,z\n1,2,3\n1,abc,3\n"),
                  {"bad_number.csv:3:", "x = \"abc\"", "expected a number"});
}

TEST(ConfigCsv, WrongColumnCountNamesFileAndLine) {
  expect_contains(csv_error("wrong_count.csv", "diameter,x,z\n\n1,2\n"),
                  {"wrong_count.csv:3:", "2 values, expected 3"});
}

TEST(ConfigCsv, UnknownColumnNamesItAndTheAllowedOnes) {
  expect_contains(
      csv_error("unknown_column.csv", "diameter,x,y,z\n1,2,0,3\n"),
      {"unknown_column.csv:1:", "unknown column \"y\"", "diameter, x, z, vx, vz, omega, fixed"});
}

TEST(ConfigCsv, MissingRequiredColumn) {
  expect_contains(csv_error("missing_column.csv", "diameter,x\n1,2\n"),
                  {"missing_column.csv:1:", "missing column \"z\""});
}

TEST(ConfigCsv, DuplicateColumn) {
  expect_contains(csv_error("duplicate_column.csv", "diameter,x,z,x\n1,2,3,4\n"),
                  {"duplicate_column.csv:1:", "column \"x\" appears twice"});
}

TEST(ConfigCsv, OutOfRangeDiameter) {
  expect_contains(csv_error("bad_diameter.csv", "diameter,x,z\n-1,2,3\n"),
                  {"bad_diameter.csv:2:", "diameter = -1", "must be > 0"});
}

TEST(ConfigCsv, BadFixedFlag) {
  expect_contains(csv_error("bad_fixed.csv", "diameter,x,z,fixed\n1,2,3,yes\n"),
                  {"bad_fixed.csv:2:", "fixed = \"yes\"", "0, 1, true or false"});
}

TEST(ConfigCsv, EmptyFile) {
  expect_contains(csv_error("empty.csv", "# nothing\n"), {"empty.csv", "header line"});
}

// ---- Bad input: one parametrized test per class ----------------------------------------------

struct BadCase {
  std::string name;
  std::string toml;
  std::vector<std::string> fragments;  // the message must contain each
};

void PrintTo(const BadCase& c, std::ostream* os) {
  *os << c.name << ":\n" << c.toml;
}

class BadConfig : public ::testing::TestWithParam<BadCase> {};

TEST_P(BadConfig, ThrowsConfigErrorNamingKeyAndValue) {
  const std::string message = error_of([] { parse(GetParam().toml); });
  EXPECT_EQ(message.rfind("case.toml: ", 0), 0u) << message;
  expect_contains(message, GetParam().fragments);
}

std::string case_name(const ::testing::TestParamInfo<BadCase>& info) {
  return info.param.name;
}

INSTANTIATE_TEST_SUITE_P(
    UnknownKey, BadConfig,
    ::testing::Values(
        BadCase{"Domain",
                "[domain]\nlength = 3\n",
                {"unknown key 'domain.length'", "allowed in [domain]: lx, height, floor"}},
        BadCase{"GrainSize",
                "[grain_size]\nd = 1\n",
                {"unknown key 'grain_size.d'",
                 "allowed in [grain_size]: distribution, diameter_min, diameter_max"}},
        BadCase{"Contact",
                "[contact]\nkn_typo = 1\n",
                {"case.toml: unknown key 'contact.kn_typo' (allowed in [contact]: kn, gamma_n, "
                 "kt, gamma_t, mu, damping, restitution)"}},
        BadCase{"Time",
                "[time]\nsteps = 10\n",
                {"unknown key 'time.steps'", "allowed in [time]: dt, steps_per_contact, duration"}},
        BadCase{"Neighbor",
                "[neighbor]\nskim = 0.1\n",
                {"unknown key 'neighbor.skim'", "allowed in [neighbor]: skin, skin_max, skin_time, sort_every"}},
        BadCase{"Quiescent",
                "[quiescent]\nhold = 3\n",
                {"unknown key 'quiescent.hold'", "allowed in [quiescent]: enabled, hold_depth, wake_depth"}},
        BadCase{"Bed",
                "[bed]\ngrains = 3\n",
                {"unknown key 'bed.grains'", "allowed in [bed]: source, file, count", "grain,"}},
        BadCase{"BedGrain",
                "[bed]\nsource = \"grains\"\n[[bed.grain]]\nx = 1\nz = 1\ny = 0\n",
                {"unknown key 'bed.grain[0].y'",
                 "allowed in [[bed.grain]]: diameter, x, z, vx, vz, omega, fixed"}},
        BadCase{"Output",
                "[output]\ndirectory = \"o\"\n",
                {"unknown key 'output.directory'", "allowed in [output]: dir,"}},
        BadCase{"SubTable", "[domain.extra]\na = 1\n", {"unknown key 'domain.extra'"}},
        BadCase{"Wind",
                "[wind]\nu = 1\n",
                {"unknown key 'wind.u'",
                 "allowed in [wind]: enabled, preset, density_ratio, reynolds, u_star, shields, "
                 "u_star_over_threshold, u_threshold,"}},
        BadCase{"Table",
                "[fluid]\nu = 1\n",
                {"unknown table [fluid]",
                 "allowed at the top level: domain, grain_size, contact, "
                 "time, neighbor, quiescent, bed, wind, output"}},
        BadCase{"TopLevelKey", "lx = 3\n", {"unknown key 'lx'", "at the top level"}}),
    case_name);

INSTANTIATE_TEST_SUITE_P(
    WrongType, BadConfig,
    ::testing::Values(
        BadCase{"StringForNumber",
                "[contact]\nmu = \"high\"\n",
                {"case.toml: contact.mu: expected a number, got a string", "\"high\""}},
        BadCase{"BoolForNumber",
                "[domain]\nlx = true\n",
                {"domain.lx: expected a number, got a boolean", "(true)"}},
        BadCase{"DateForNumber",
                "[time]\nduration = 1979-05-27\n",
                {"time.duration: expected a number, got a date", "1979-05-27"}},
        BadCase{"FloatForInteger",
                "[bed]\ncount = 2000.5\n",
                {"bed.count: expected an integer, got a floating-point number", "2000.5"}},
        BadCase{"NumberForString",
                "[output]\ndir = 3\n",
                {"output.dir: expected a string, got an integer", "(3)"}},
        BadCase{"NumberForChoice",
                "[domain]\nfloor = 1\n",
                {"domain.floor: expected a string, got an integer", "(1)"}},
        BadCase{"StringForBool",
                "[bed]\ninclude_floor = \"yes\"\n",
                {"bed.include_floor: expected true or false, got a string", "\"yes\""}},
        BadCase{"NumberForList",
                "[output]\ntrack = 3\n",
                {"output.track: expected an array of integers, got an integer", "(3)"}},
        BadCase{"StringInList",
                "[output]\ntrack = [1, \"a\"]\n",
                {"output.track[1]: expected an integer, got a string", "\"a\""}},
        BadCase{"NumberForTable", "domain = 3\n", {"domain: expected a table, got an integer"}},
        BadCase{"NumberForGrainTables",
                "[bed]\ngrain = 3\n",
                {"bed.grain: expected [[bed.grain]] tables, got an integer", "(3)"}},
        BadCase{"StringInGrain",
                "[[bed.grain]]\ndiameter = \"1\"\n",
                {"bed.grain[0].diameter: expected a number, got a string", "\"1\""}},
        BadCase{"StringForWindNumber",
                "[wind]\nu_star = \"fast\"\n",
                {"wind.u_star: expected a number, got a string", "\"fast\""}},
        BadCase{"NumberForWindBool",
                "[wind]\nenabled = 0\n",
                {"wind.enabled: expected true or false, got an integer", "(0)"}},
        BadCase{"FloatForSolveEvery",
                "[wind]\nsolve_every = 2.5\n",
                {"wind.solve_every: expected an integer, got a floating-point number", "2.5"}},
        BadCase{"BoolForPreset",
                "[wind]\npreset = true\n",
                {"wind.preset: expected a string, got a boolean", "(true)"}}),
    case_name);

INSTANTIATE_TEST_SUITE_P(
    OutOfRange, BadConfig,
    ::testing::Values(
        BadCase{"Length", "[domain]\nlx = -3\n", {"case.toml: domain.lx = -3: must be > 0"}},
        BadCase{"Height", "[domain]\nheight = 0\n", {"domain.height = 0: must be > 0"}},
        BadCase{"QuiescentCheckInterval", "[quiescent]\ncheck_interval = 0\n",
                {"quiescent.check_interval = 0: must be > 0"}},
        BadCase{"NotFinite",
                "[domain]\nheight = inf\n",
                {"domain.height = inf: must be a finite number"}},
        BadCase{"NotANumber",
                "[neighbor]\nskin = nan\n",
                {"neighbor.skin = nan: must be a finite number"}},
        BadCase{"DiameterMin",
                "[grain_size]\ndiameter_min = 0\n",
                {"grain_size.diameter_min = 0: must be > 0"}},
        BadCase{"DiameterMax",
                "[grain_size]\ndiameter_max = -1.5\n",
                {"grain_size.diameter_max = -1.5: must be > 0"}},
        BadCase{"Stiffness", "[contact]\nkn = 0\n", {"contact.kn = 0: must be > 0"}},
        BadCase{"TangentialStiffness", "[contact]\nkt = -2\n", {"contact.kt = -2: must be > 0"}},
        BadCase{"Damping", "[contact]\ngamma_n = -0.5\n", {"contact.gamma_n = -0.5: must be >= 0"}},
        BadCase{"TangentialDamping",
                "[contact]\ngamma_t = -1\n",
                {"contact.gamma_t = -1: must be >= 0"}},
        BadCase{"Friction", "[contact]\nmu = -0.1\n", {"contact.mu = -0.1: must be >= 0"}},
        BadCase{"TimeStep", "[time]\ndt = -0.001\n", {"time.dt = -0.001: must be >= 0"}},
        BadCase{"StepsPerContact",
                "[time]\nsteps_per_contact = 4.5\n",
                {"time.steps_per_contact = 4.5: must be >= 5"}},
        BadCase{"Duration", "[time]\nduration = -1\n", {"time.duration = -1: must be >= 0"}},
        BadCase{"Skin", "[neighbor]\nskin = 0\n", {"neighbor.skin = 0: must be > 0"}},
        BadCase{"NegativeCount", "[bed]\ncount = -5\n", {"bed.count = -5: must be >= 0"}},
        BadCase{"NegativeSeed", "[bed]\nseed = -1\n", {"bed.seed = -1: must be >= 0"}},
        BadCase{"Amplitude", "[bed]\namplitude = -0.5\n", {"bed.amplitude = -0.5: must be >= 0"}},
        BadCase{"WavenumberMode",
                "[bed]\nwavenumber_mode = 0\n",
                {"bed.wavenumber_mode = 0: must be >= 1"}},
        BadCase{"WavenumberModeTooLarge",
                "[bed]\nwavenumber_mode = 3000000000\n",
                {"bed.wavenumber_mode = 3000000000: must be <= 2147483647"}},
        BadCase{"Tolerance",
                "[bed]\nke_per_grain_tolerance = 0\n",
                {"bed.ke_per_grain_tolerance = 0: must be > 0"}},
        BadCase{
            "SettleTime", "[bed]\nmax_settle_time = 0\n", {"bed.max_settle_time = 0: must be > 0"}},
        BadCase{"TimeseriesInterval",
                "[output]\ntimeseries_interval = -1\n",
                {"output.timeseries_interval = -1: must be >= 0"}},
        BadCase{"SnapshotInterval",
                "[output]\nsnapshot_interval = -1\n",
                {"output.snapshot_interval = -1: must be >= 0"}},
        BadCase{"ProgressInterval",
                "[output]\nprogress_interval = -1\n",
                {"output.progress_interval = -1: must be >= 0"}},
        BadCase{"TrackInterval",
                "[output]\ntrack_interval = -0.5\n",
                {"output.track_interval = -0.5: must be >= 0"}},
        BadCase{"TrackId", "[output]\ntrack = [-1]\n", {"output.track[0] = -1: must be >= 0"}},
        BadCase{"GrainDiameter",
                "[bed]\nsource = \"grains\"\n[[bed.grain]]\ndiameter = 0\nx = 1\nz = 1\n",
                {"bed.grain[0].diameter = 0: must be > 0"}},
        BadCase{"DensityRatioOne",
                "[wind]\ndensity_ratio = 1\n",
                {"wind.density_ratio = 1: must be > 1"}},
        BadCase{"DensityRatioBelowOne",
                "[wind]\ndensity_ratio = 0.5\n",
                {"wind.density_ratio = 0.5: must be > 1"}},
        BadCase{"Reynolds", "[wind]\nreynolds = 0\n", {"wind.reynolds = 0: must be > 0"}},
        BadCase{"UStar", "[wind]\nu_star = -2\n", {"wind.u_star = -2: must be >= 0"}},
        BadCase{"Shields",
                "[wind]\nshields = -0.1\n",
                {"wind.shields = -0.1: must be >= 0"}},
        BadCase{"UThreshold",
                "[wind]\nu_threshold = -1\n",
                {"wind.u_threshold = -1: must be >= 0"}},
        BadCase{"SolveEveryZero",
                "[wind]\nsolve_every = 0\n",
                {"wind.solve_every = 0: must be >= 1"}},
        BadCase{"SolveEveryNegative",
                "[wind]\nsolve_every = -3\n",
                {"wind.solve_every = -3: must be >= 0"}},
        BadCase{"AveragingTime",
                "[wind]\naveraging_time = 0\n",
                {"wind.averaging_time = 0: must be > 0"}},
        BadCase{"GridSpacing", "[wind]\ndz = 0\n", {"wind.dz = 0: must be > 0"}},
        BadCase{"StretchBelowOne",
                "[wind]\nstretch = 0.99\n",
                {"wind.stretch = 0.99: must be >= 1"}},
        BadCase{"MixingLengthSeed",
                "[wind]\nmixing_length_seed = 0\n",
                {"wind.mixing_length_seed = 0: must be > 0"}},
        BadCase{"BedDx", "[wind]\nbed_dx = -2\n", {"wind.bed_dx = -2: must be > 0"}},
        BadCase{"WindNotFinite",
                "[wind]\nkappa = inf\n",
                {"wind.kappa = inf: must be a finite number"}},
        BadCase{"ProfileInterval",
                "[output]\nprofile_interval = -1\n",
                {"output.profile_interval = -1: must be >= 0"}},
        BadCase{"AverageStart",
                "[output]\naverage_start = -0.5\n",
                {"output.average_start = -0.5: must be >= 0"}}),
    case_name);

INSTANTIATE_TEST_SUITE_P(
    BadChoice, BadConfig,
    ::testing::Values(
        BadCase{"Floor",
                "[domain]\nfloor = \"wavy\"\n",
                {"case.toml: domain.floor = \"wavy\": must be one of \"rough\", \"flat\""}},
        BadCase{"Distribution",
                "[grain_size]\ndistribution = \"gaussian\"\n",
                {"grain_size.distribution = \"gaussian\": must be one of \"uniform\", \"mono\""}},
        BadCase{"Source",
                "[bed]\nsource = \"poured\"\n",
                {"bed.source = \"poured\": must be one of \"pour\", \"file\", \"grains\""}},
        BadCase{"Shape",
                "[bed]\nshape = \"Sine\"\n",
                {"bed.shape = \"Sine\": must be one of \"flat\", \"sine\""}},
        BadCase{"Preset",
                "[wind]\npreset = \"venus\"\n",
                {"wind.preset = \"venus\": must be one of \"none\", \"earth\", \"mars\""}}),
    case_name);

const std::string kGrains = "[bed]\nsource = \"grains\"\n";
std::string grain(const std::string& keys) {
  return "[[bed.grain]]\n" + keys + "\n";
}

INSTANTIATE_TEST_SUITE_P(
    Contradiction, BadConfig,
    ::testing::Values(
        BadCase{"QuiescentWakesWhereItHolds",
                "[quiescent]\nenabled = true\nhold_depth = 3\nwake_depth = 3\n",
                {"quiescent.wake_depth = 3 must be below quiescent.hold_depth = 3"}},
        BadCase{"BoxTooNarrow",
                "[domain]\nlx = 4\n",
                {"domain.lx = 4 is too small", "grain_size.diameter_max", "neighbor.skin",
                 "3 * (1.2 + 0.5) = 5.1"}},
        BadCase{"BoxTooNarrowForExplicitGrain",
                "[domain]\nlx = 8\n" + kGrains + grain("diameter = 2.5\nx = 1\nz = 2"),
                {"domain.lx = 8 is too small", "bed.grain[0].diameter", "3 * (2.5 + 0.5) = 9"}},
        BadCase{"PouredBedTooDeep",
                "[bed]\ncount = 200000\n",
                {"bed.count = 200000", "domain.lx = 150", "domain.height = 1000"}},
        BadCase{"PouredBedTooDeepInLowBox",
                "[domain]\nheight = 20\n",
                {"bed.count = 2000", "domain.height = 20"}},
        BadCase{"DiameterMinAboveMax",
                "[grain_size]\ndiameter_min = 1.5\n",
                {"grain_size.diameter_min = 1.5", "grain_size.diameter_max = 1.2"}},
        BadCase{"MonoWithTwoDiameters",
                "[grain_size]\ndistribution = \"mono\"\n",
                {"grain_size.distribution = \"mono\"", "diameter_min == grain_size.diameter_max",
                 "0.8 and 1.2"}},
        BadCase{"PourWithoutGrains",
                "[bed]\ncount = 0\n",
                {"bed.count = 0: must be >= 1 when bed.source = \"pour\""}},
        BadCase{"FileWithoutFile",
                "[bed]\nsource = \"file\"\n",
                {"bed.source = \"file\" needs bed.file", "bed.file = \"\""}},
        BadCase{
            "GrainsWithoutGrains", kGrains, {"bed.source = \"grains\" needs at least one grain"}},
        BadCase{"GrainsWithOtherSource",
                grain("x = 1\nz = 1"),
                {"bed.source = \"pour\" ignores explicit grains (1 given"}},
        BadCase{"SineWithoutAmplitude",
                "[bed]\nshape = \"sine\"\n",
                {"bed.shape = \"sine\" needs bed.amplitude > 0", "bed.amplitude = 0"}},
        BadCase{"GrainBeyondLx",
                kGrains + grain("x = 150\nz = 1"),
                {"bed.grain[0] (diameter = 1, x = 150, z = 1)",
                 "x = 150 must be in [0, "
                 "domain.lx = 150)"}},
        BadCase{"GrainAtNegativeX",
                kGrains + grain("x = -0.5\nz = 1"),
                {"bed.grain[0]", "x = -0.5 must be in [0"}},
        BadCase{"GrainBelowFloor",
                kGrains + grain("x = 1\nz = 0.25"),
                {"bed.grain[0] (diameter = 1, x = 1, z = 0.25)", "z - diameter/2 = -0.25"}},
        BadCase{"GrainAboveTop",
                kGrains + grain("x = 1\nz = 999.75"),
                {"bed.grain[0]", "z + diameter/2 = 1000.25", "domain.height = 1000"}},
        BadCase{
            "GrainsOverlap",
            kGrains + grain("x = 10\nz = 1") + grain("x = 20\nz = 1") + grain("x = 10.5\nz = 1"),
            {"bed.grain[0] (diameter = 1, x = 10, z = 1)",
             "bed.grain[2] (diameter = 1, x = 10.5, z = 1)", "overlap by 0.5 d",
             "10 % of the smaller diameter (0.1 d)"}},
        BadCase{"GrainsOverlapAcrossPeriodicBoundary",
                kGrains + grain("x = 149.8\nz = 1") + grain("x = 0.2\nz = 1.3"),
                {"bed.grain[0]", "bed.grain[1]", "overlap by 0.5 d"}},
        BadCase{"TrackIdTwice",
                "[output]\ntrack = [4, 2, 4]\n",
                {"output.track lists grain id 4 twice", "output.track[0]", "output.track[2]"}}),
    case_name);

TEST(ConfigContradiction, TouchingAndSlightlyOverlappingGrainsAreAccepted) {
  // Resting on a flat floor (z = d/2) and overlapping by 5 % of a diameter are both fine.
  const Config c = parse("[domain]\nfloor = \"flat\"\n" + kGrains + grain("x = 0.25\nz = 0.5") +
                         grain("x = 149.3\nz = 0.5"));
  EXPECT_EQ(c.bed.grains.size(), 2u);
}

TEST(ConfigContradiction, OverlappingFixedGrainsAreAccepted) {
  const Config c = parse(kGrains + grain("x = 10\nz = 0.5\nfixed = true") +
                         grain("x = 10.3\nz = 0.5\nfixed = true") + grain("x = 12\nz = 0.5"));
  EXPECT_EQ(c.bed.grains.size(), 3u);
}

TEST(ConfigSyntax, ErrorNamesLineAndColumn) {
  const std::string message = error_of([] { parse("[domain]\nlx = = 3\n"); });
  expect_contains(message, {"case.toml: TOML syntax error at line 2, column"});
}

TEST(ConfigSyntax, DuplicateKeyIsASyntaxError) {
  const std::string message = error_of([] { parse("[domain]\nlx = 3\nlx = 4\n"); });
  expect_contains(message, {"case.toml: TOML syntax error at line 3", "lx"});
}

// ---- validate on a Config built in code --------------------------------------------------------

TEST(ConfigValidate, ChecksTheBoundsOfABuiltConfig) {
  Config c;
  c.domain.lx = -1;
  expect_contains(error_of([&] { validate(c); }), {"domain.lx = -1: must be > 0"});
  c = Config{};
  c.grain_size.distribution = "bimodal";
  expect_contains(error_of([&] { validate(c); }),
                  {"grain_size.distribution = \"bimodal\": must be one of \"uniform\", \"mono\""});
  c = Config{};
  c.bed.seed = 1ull << 63;
  expect_contains(error_of([&] { validate(c); }),
                  {"bed.seed = 9223372036854775808: must be <= 9223372036854775807"});
  c = Config{};
  c.wind.stretch = 0.5;
  expect_contains(error_of([&] { validate(c); }), {"wind.stretch = 0.5: must be >= 1"});
  c = Config{};
  c.wind.preset = WindPreset{7};
  expect_contains(error_of([&] { validate(c); }),
                  {"wind.preset = \"(invalid)\": must be one of \"none\", \"earth\", \"mars\""});
}

// ---- Files ----------------------------------------------------------------------------------

TEST(ConfigFile, MissingFileNamesPathAndReason) {
  const std::string path = kData + "/no_such_case.toml";
  expect_contains(error_of([&] { load_config_file(path); }), {path, "no such file"});
}

TEST(ConfigFile, DirectoryNamesPathAndReason) {
  expect_contains(error_of([] { load_config_file(kData); }), {kData, "is a directory"});
}

TEST(ConfigFile, UnreadableFileNamesPathAndReason) {
  if (geteuid() == 0) GTEST_SKIP() << "root reads any file: cannot make one unreadable";
  const std::string path = write_temp("unreadable.toml", "");
  ASSERT_EQ(chmod(path.c_str(), 0), 0);
  expect_contains(error_of([&] { load_config_file(path); }), {path, "Permission denied"});
}

TEST(ConfigFile, MessagesNameTheFile) {
  const std::string path = write_temp("bad_case.toml", "[domain]\nlx = -3\n");
  expect_contains(error_of([&] { load_config_file(path); }), {path + ": domain.lx = -3"});
}

// ---- docs/config.md stays true ---------------------------------------------------------------

// The texts of the ```<language> blocks of the docs.
std::vector<std::string> doc_blocks(const std::string& language) {
  const std::string docs = read_file(kDocs);
  const std::string fence = "```" + language + "\n";
  std::vector<std::string> blocks;
  for (auto at = docs.find(fence); at != std::string::npos; at = docs.find(fence, at + 1)) {
    const auto start = at + fence.size();
    blocks.push_back(docs.substr(start, docs.find("```", start) - start));
  }
  return blocks;
}

TEST(ConfigDocs, DocumentEveryKey) {
  const std::string docs = read_file(kDocs);
  ASSERT_FALSE(docs.empty()) << kDocs;
  for (const std::string& key : kAllKeys) {
    EXPECT_NE(docs.find("| `" + key + "`"), std::string::npos) << key;
  }
  for (const std::string& key : kGrainKeys) {
    EXPECT_NE(docs.find("| `bed.grain[i]." + key + "`"), std::string::npos) << key;
  }
}

TEST(ConfigDocs, ExampleCasesAndCsvAreValid) {
  const std::vector<std::string> examples = doc_blocks("toml");
  ASSERT_EQ(examples.size(), 2u);
  for (const std::string& example : examples) {
    EXPECT_NO_THROW(parse_config(example, "docs example", kData)) << example;
  }
  const std::vector<std::string> csv = doc_blocks("csv");
  ASSERT_EQ(csv.size(), 1u);
  const std::string path = write_temp("docs_example.csv", csv[0]);
  const Config c = parse("[bed]\nsource = \"grains\"\ncsv = \"" + path + "\"\n");
  EXPECT_EQ(c.bed.grains.size(), 3u);
}

}  // namespace
}  // namespace ripples
