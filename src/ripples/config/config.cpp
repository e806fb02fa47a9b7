// Reading, checking and writing the configuration of a run (config.hpp; every key is documented
// in docs/config.md).
//
// Every section's keys are listed once, in a `fields` function below, with their bound, unit and
// meaning. Visitors walk those lists: Reader (TOML -> Config), RangeChecker (the per-key bounds
// in validate), Writer (to_toml) and, for explicit grains, KeyLister and CellSetter (the CSV
// columns). A key added to a `fields` list is therefore read, checked, written and accepted as
// a CSV column with no other change.
#include "ripples/core/box.hpp"
#include "ripples/config/config.hpp"

#include "ripples/physics/contact_law.hpp"
#include "ripples/physics/presets.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <toml++/toml.h>

#include "ripples/config/threshold_file.hpp"
#include "ripples/config/toml_file.hpp"

#include <algorithm>
#include <array>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <concepts>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <numeric>
#include <optional>
#include <sstream>
#include <string_view>
#include <type_traits>
#include <unordered_map>
#include <utility>

namespace ripples {
namespace {

namespace fs = std::filesystem;


std::string dotted(std::string_view prefix, std::string_view key) {
  return prefix.empty() ? std::string(key) : fmt::format("{}.{}", prefix, key);
}

std::string indexed(std::string_view key, std::size_t i) {
  return fmt::format("{}[{}]", key, i);
}

// A TOML basic string: quoted, with backslash escapes.
std::string toml_string(std::string_view s) {
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) {
      out += fmt::format("\\u{:04X}", static_cast<unsigned>(static_cast<unsigned char>(c)));
    } else {
      out += c;
    }
  }
  return out + '"';
}

// ------------------------------------------------------------------------------------------------
// The schema: bounds, choices and the key lists.

// A lower bound on a number (every bound this configuration needs is one).
struct Bound {
  enum Op { none, above, at_least } op = none;
  double value = 0;

  bool admits(double x) const { return op == none || (op == above ? x > value : x >= value); }
  std::string describe() const {
    return fmt::format("must be {} {}", op == above ? ">" : ">=", value);
  }
};
constexpr Bound any{};
constexpr Bound positive{Bound::above, 0};
constexpr Bound non_negative{Bound::at_least, 0};
constexpr Bound above_one{Bound::above, 1};
constexpr Bound at_least(double v) {
  return {Bound::at_least, v};
}

// What the reader, checker and writer need to know about a key besides its name and type.
struct Spec {
  Bound bound;
  std::string_view unit;  // "-" for a pure number, a name or a path
  std::string_view doc;   // one line, written above the key by to_toml
};

template <class T>
struct Choice {
  std::string_view name;
  T value;
};

constexpr std::array<Choice<FloorKind>, 2> kFloors{
    {{"rough", FloorKind::rough}, {"flat", FloorKind::flat}}};
constexpr std::array<Choice<std::string_view>, 2> kDistributions{
    {{"uniform", "uniform"}, {"mono", "mono"}}};
constexpr std::array<Choice<BedSource>, 3> kSources{
    {{"pour", BedSource::pour}, {"file", BedSource::file}, {"grains", BedSource::grains}}};
constexpr std::array<Choice<BedShape>, 2> kShapes{
    {{"flat", BedShape::flat}, {"sine", BedShape::sine}}};
constexpr std::array<Choice<DampingKind>, 2> kDampings{
    {{"fixed", DampingKind::fixed}, {"restitution", DampingKind::restitution}}};
constexpr std::array<Choice<WindPreset>, 3> kPresets{
    {{"none", WindPreset::none}, {"earth", WindPreset::earth}, {"mars", WindPreset::mars}}};

template <class U, std::size_t N>
std::string choice_list(const std::array<Choice<U>, N>& choices) {
  std::vector<std::string> names;
  for (const auto& c : choices) names.push_back(toml_string(c.name));
  return fmt::format("{}", fmt::join(names, ", "));
}

// The name of `value` among `choices`; a string that is none of them is returned as it is.
template <class T, class U, std::size_t N>
std::string choice_name(const T& value, const std::array<Choice<U>, N>& choices) {
  for (const auto& c : choices) {
    if (c.value == value) return std::string(c.name);
  }
  if constexpr (std::is_convertible_v<T, std::string_view>) {
    return std::string(value);
  } else {
    return "(invalid)";
  }
}

template <class T, class U>
concept Is = std::same_as<std::remove_const_t<T>, U>;

template <class V, Is<DomainConfig> S>
void fields(V& v, S& s) {
  v.field("lx", s.lx, {positive, "d", "periodic length along x (wind direction)"});
  v.field("height", s.height, {positive, "d", "height of the reflecting top wall"});
  v.choice("floor", s.floor, kFloors,
           {any, "-", "bottom: \"rough\" (one layer of glued grains) or \"flat\""});
}

template <class V, Is<GrainSizeConfig> S>
void fields(V& v, S& s) {
  v.choice("distribution", s.distribution, kDistributions,
           {any, "-",
            "\"uniform\" in [diameter_min, diameter_max], or \"mono\" (diameter_min == "
            "diameter_max)"});
  v.field("diameter_min", s.diameter_min, {positive, "d", "smallest grain diameter"});
  v.field("diameter_max", s.diameter_max, {positive, "d", "largest grain diameter"});
}

template <class V, Is<ContactConfig> S>
void fields(V& v, S& s) {
  v.field("kn", s.kn, {positive, "m g/d", "normal stiffness"});
  v.field("gamma_n", s.gamma_n, {non_negative, "m sqrt(g/d)", "normal damping coefficient"});
  v.field("kt", s.kt, {positive, "m g/d", "tangential stiffness (default (2/7) kn)"});
  v.field("gamma_t", s.gamma_t,
          {non_negative, "m sqrt(g/d)", "tangential damping coefficient (default gamma_n / 2)"});
  v.field("mu", s.mu, {non_negative, "-", "Coulomb friction coefficient"});
  v.choice("damping", s.damping, kDampings,
           {any, "-",
            "\"fixed\" (gamma_n, gamma_t for every pair) or \"restitution\" (each pair's from its masses, one e)"});
  v.field("restitution", s.restitution,
          {non_negative, "-", "damping = \"restitution\": e of every impact; 0: two d-grains' under gamma_n"});
}

template <class V, Is<TimeConfig> S>
void fields(V& v, S& s) {
  v.field("dt", s.dt,
          {non_negative, "sqrt(d/g)", "time step; 0 = automatic, t_c / steps_per_contact"});
  v.field("steps_per_contact", s.steps_per_contact,
          {at_least(5), "-", "time steps per binary contact time t_c (automatic dt)"});
  v.field("duration", s.duration,
          {non_negative, "sqrt(d/g)", "simulated time of `ripples run` after the bed is ready"});
}

template <class V, Is<NeighborConfig> S>
void fields(V& v, S& s) {
  v.field("skin", s.skin, {positive, "d", "Verlet skin"});
  v.field("skin_max", s.skin_max,
          {non_negative, "d", "largest per-grain skin (fast grains); 0 or <= skin: one skin for all"});
  v.field("skin_time", s.skin_time,
          {positive, "sqrt(d/g)", "a grain's skin is 2 |v| skin_time, between skin and skin_max"});
  v.field("sort_every", s.sort_every,
          {non_negative, "steps", "re-sort the grains by cell this often (memory locality, threads); 0: never"});
}

template <class V, Is<QuiescentConfig> S>
void fields(V& v, S& s) {
  v.field("enabled", s.enabled, {any, "-", "hold the grains deep in a bed at rest in place (skipped by the step)"});
  v.field("hold_depth", s.hold_depth, {positive, "d", "depth of packed bed below which a grain at rest may be held"});
  v.field("wake_depth", s.wake_depth, {non_negative, "d", "a held grain wakes when the bed above it is thinner"});
  v.field("rest_distance", s.rest_distance, {positive, "d", "at rest: moved less than this between two checks"});
  v.field("rest_time", s.rest_time, {non_negative, "sqrt(d/g)", "at rest at every check over this long before held"});
  v.field("check_interval", s.check_interval, {positive, "sqrt(d/g)", "time between two checks of depth and rest"});
  v.field("wake_distance", s.wake_distance,
          {positive, "d", "an awake grain that moved this far since the last check wakes the held grains it touches"});
  v.field("wake_delay", s.wake_delay,
          {non_negative, "sqrt(d/g)", "the longest a held grain marked to wake waits for the next neighbour rebuild"});
  v.field("wake_load", s.wake_load,
          {positive, "-", "change of a held grain's load, in (|its reference load| + m g), that wakes it"});
  v.field("column", s.column, {positive, "d", "width of the columns the depth is measured in"});
}

template <class V, Is<ExplicitGrain> S>
void fields(V& v, S& s) {
  v.field("diameter", s.diameter, {positive, "d", "diameter"});
  v.field("x", s.x, {any, "d", "centre, along the wind"});
  v.field("z", s.z, {any, "d", "centre, height"});
  v.field("vx", s.vx, {any, "sqrt(g d)", "velocity along x"});
  v.field("vz", s.vz, {any, "sqrt(g d)", "velocity along z"});
  v.field("omega", s.omega, {any, "sqrt(g/d)", "spin about y"});
  v.field("fixed", s.fixed, {any, "-", "glued in place"});
}

template <class V, Is<BedConfig> S>
void fields(V& v, S& s) {
  v.choice("source", s.source, kSources,
           {any, "-", "\"pour\" a new bed, load a saved one (\"file\") or list \"grains\""});
  v.field("file", s.file, {any, "path", "bed file to load (source = \"file\")"});
  v.field("count", s.count, {any, "-", "free grains poured (source = \"pour\", >= 1)"});
  v.choice("shape", s.shape, kShapes, {any, "-", "poured bed: \"flat\" or \"sine\""});
  v.field("amplitude", s.amplitude, {non_negative, "d", "sine bed: Z(x) = amplitude sin(k x)"});
  v.field("wavenumber_mode", s.wavenumber_mode, {at_least(1), "-", "sine bed: k = 2 pi mode / lx"});
  v.field("ke_per_grain_tolerance", s.ke_per_grain_tolerance,
          {positive, "m g d", "settle until the mean kinetic energy per grain is below this"});
  v.field("max_settle_time", s.max_settle_time,
          {positive, "sqrt(d/g)", "give up settling after this"});
  v.field("seed", s.seed, {any, "-", "random seed"});
  v.grains("grain", s.grains, {any, "-", "explicit grains (source = \"grains\")"});
  v.field(
      "csv", s.csv,
      {any, "path",
       "CSV file of more explicit grains; to_toml lists them as [[bed.grain]] and empties this"});
  v.field("include_floor", s.include_floor,
          {any, "-", "explicit scenarios: add the rough floor layer too"});
}

template <class V, Is<WindConfig> S>
void fields(V& v, S& s) {
  v.field("enabled", s.enabled, {any, "-", "blow the wind (false: grains only)"});
  v.choice("preset", s.preset, kPresets,
           {any, "-", "\"earth\" or \"mars\" (paper Table S1) sets density_ratio and reynolds"});
  v.field("density_ratio", s.density_ratio, {above_one, "-", "s = rho_p / rho_f"});
  v.field("reynolds", s.reynolds, {positive, "-", "grain Reynolds number R = (d/nu) sqrt((s-1) g d)"});
  v.field("u_star", s.u_star, {non_negative, "sqrt(g d)", "shear velocity (one of u_star, shields, u_star_over_threshold)"});
  v.field("shields", s.shields, {non_negative, "-", "Shields number rho_f u_*^2 / ((rho_p - rho_f) g d)"});
  v.field("u_star_over_threshold", s.u_star_over_threshold,
          {non_negative, "-", "u_* / u_th, with u_threshold"});
  v.field("u_threshold", s.u_threshold, {non_negative, "sqrt(g d)", "threshold shear velocity u_th"});
  v.field("threshold_file", s.threshold_file,
          {any, "path", "threshold.toml of `ripples threshold`: sets u_threshold; to_toml writes the value and empties this"});
  v.field("ramp_time", s.ramp_time, {non_negative, "sqrt(d/g)", "u_* ramps up linearly over this time; 0: at once"});
  v.field("spin_up_u_star", s.spin_up_u_star,
          {non_negative, "sqrt(g d)", "wind of the spin-up (with spin_up_time): starts transport from rest; 0: none"});
  v.field("spin_up_time", s.spin_up_time,
          {non_negative, "sqrt(d/g)", "the wind blows at spin_up_u_star for this time, then at u_*; 0: none"});
  v.field("solve_every", s.solve_every, {at_least(1), "-", "DEM steps between fluid solves (n_f)"});
  v.field("averaging_time", s.averaging_time,
          {positive, "sqrt(d/g)", "averaging time of the grain-borne stress and the bed elevation"});
  v.field("column_depth", s.column_depth,
          {non_negative, "d", "bottom of the fluid column (u = 0) below the initial bed surface"});
  v.field("dz", s.dz, {positive, "d", "fluid grid spacing near the bed"});
  v.field("z_uniform", s.z_uniform, {positive, "d", "uniform grid up to this height, stretched above"});
  v.field("stretch", s.stretch, {at_least(1), "-", "growth of the grid spacing per node above z_uniform"});
  v.field("kappa", s.kappa, {positive, "-", "von Karman constant"});
  v.field("mixing_length_rc", s.mixing_length_rc, {positive, "-", "mixing-length damping Reynolds number R_c"});
  v.field("mixing_length_seed", s.mixing_length_seed, {positive, "d", "mixing length at the bottom of the column"});
  v.field("bed_following", s.bed_following,
          {any, "-", "fluid velocity taken at z - Z(x) (false: at z, for single-grain scenarios)"});
  v.field("bed_dx", s.bed_dx, {positive, "d", "column width of the bed elevation Z(x)"});
  v.field("bed_volume_fraction", s.bed_volume_fraction,
          {non_negative, "-", "phi_b for Z(x); 0: measured on the initial bed"});
}

template <class V, Is<OutputConfig> S>
void fields(V& v, S& s) {
  v.field("dir", s.dir, {any, "path", "output folder"});
  v.field("timeseries_interval", s.timeseries_interval,
          {non_negative, "sqrt(d/g)", "between time-series samples"});
  v.field("snapshot_interval", s.snapshot_interval,
          {non_negative, "sqrt(d/g)", "between snapshots, 0 disables them"});
  v.field("progress_interval", s.progress_interval,
          {non_negative, "s of wall time", "between progress lines, 0 disables them"});
  v.field("track", s.track, {any, "-", "ids of the grains whose trajectories are recorded"});
  v.field("track_interval", s.track_interval,
          {non_negative, "sqrt(d/g)", "between trajectory samples"});
  v.field("profile_interval", s.profile_interval,
          {non_negative, "sqrt(d/g)", "between profiles (wind, stresses, volume fraction) and Z(x); 0 disables"});
  v.field("average_start", s.average_start,
          {non_negative, "sqrt(d/g)", "time-averaged profiles from this time on"});
  v.field("checkpoint_interval", s.checkpoint_interval,
          {non_negative, "sqrt(d/g)", "simulated time between checkpoints (DIR/checkpoint.h5); 0: none by time"});
  v.field("checkpoint_wall_interval", s.checkpoint_wall_interval,
          {non_negative, "s of wall time", "wall-clock time between checkpoints; 0: none by wall time"});
}

template <class V, Is<ChecksConfig> S>
void fields(V& v, S& s) {
  v.field("interval", s.interval,
          {at_least(1), "-", "DEM steps between scans for NaN/Inf, grains out of the box, count and volume"});
  v.field("max_overlap", s.max_overlap,
          {positive, "d", "largest overlap allowed between two grains or a grain and the wall (every step)"});
}

template <class V, Is<DiagnosticsConfig> S>
void fields(V& v, S& s) {
  v.field("enabled", s.enabled, {any, "-", "record the transport diagnostics (with the wind)"});
  v.field("every", s.every, {at_least(1), "-", "DEM steps between two diagnostic samples"});
  v.field("volume_every", s.volume_every,
          {at_least(1), "-", "diagnostic samples between two samples of the volume fraction profile"});
  v.field("dz", s.dz, {positive, "d", "bin height of the vertical profiles"});
  v.field("level_min", s.level_min, {any, "d", "lowest hop level, from the initial bed surface"});
  v.field("level_max", s.level_max, {any, "d", "highest hop level, from the initial bed surface"});
  v.field("level_step", s.level_step, {positive, "d", "spacing of the hop levels"});
  v.field("upper_altitude", s.upper_altitude,
          {positive, "d", "altitude above the bed of the upper-layer hop length distribution"});
  v.field("reptation_height", s.reptation_height,
          {positive, "d", "hop height below which a hop is reptation, above which saltation"});
  v.field("collision_speed", s.collision_speed,
          {non_negative, "sqrt(g d)", "approach speed above which a new contact counts as a collision"});
  v.field("block_time", s.block_time, {positive, "sqrt(d/g)", "block length of averages and error bars"});
  v.field("x_bin", s.x_bin, {positive, "d", "bin width of the profiles along x"});
}

template <class V, Is<Config> S>
void fields(V& v, S& s) {
  v.section("domain", s.domain);
  v.section("grain_size", s.grain_size);
  v.section("contact", s.contact);
  v.section("time", s.time);
  v.section("neighbor", s.neighbor);
  v.section("quiescent", s.quiescent);
  v.section("bed", s.bed);
  v.section("wind", s.wind);
  v.section("output", s.output);
  v.section("diagnostics", s.diagnostics);
  v.section("checks", s.checks);
}

// ------------------------------------------------------------------------------------------------
// Reading TOML.

std::string_view type_name(toml::node_type type) {
  switch (type) {
    case toml::node_type::string:
      return "a string";
    case toml::node_type::integer:
      return "an integer";
    case toml::node_type::floating_point:
      return "a floating-point number";
    case toml::node_type::boolean:
      return "a boolean";
    case toml::node_type::date:
      return "a date";
    case toml::node_type::time:
      return "a time";
    case toml::node_type::date_time:
      return "a date-time";
    case toml::node_type::array:
      return "an array";
    case toml::node_type::table:
      return "a table";
    case toml::node_type::none:
      break;
  }
  return "nothing";
}

// " (value)" for a scalar, so that a message shows what was written; nothing for a table or array.
std::string shown_value(const toml::node& node) {
  if (node.is_table() || node.is_array()) return "";
  if (const auto* s = node.as_string()) return fmt::format(" ({})", toml_string(s->get()));
  std::ostringstream text;
  node.visit([&](const auto& value) { text << value; });
  return fmt::format(" ({})", text.str());
}

// Reads one TOML table into a struct through its `fields` list, and rejects the keys the list
// does not name. Absent keys keep the value they have (the struct default).
class Reader {
 public:
  // `path`: the table's dotted name ("" for the document); `where`: how messages place it.
  Reader(const std::string& origin, std::string path, std::string where, const toml::table* table)
      : origin_(origin), path_(std::move(path)), where_(std::move(where)), table_(table) {}

  template <class S>
  void section(std::string_view key, S& s) {
    const toml::node* node = find(key);
    if (node && !node->is_table()) type_error(key, "a table", *node);
    const std::string path = dotted(path_, key);
    Reader reader(origin_, path, fmt::format("in [{}]", path), node ? node->as_table() : nullptr);
    fields(reader, s);
    reader.finish();
  }

  template <class T>
  void field(std::string_view key, T& value, const Spec&) {
    if (const toml::node* node = find(key)) read(key, *node, value);
  }

  template <class T, class U, std::size_t N>
  void choice(std::string_view key, T& value, const std::array<Choice<U>, N>& choices,
              const Spec&) {
    const toml::node* node = find(key);
    if (!node) return;
    std::string name;
    read(key, *node, name);
    const auto it = std::ranges::find(choices, name, &Choice<U>::name);
    if (it == choices.end()) {
      config_fail("{}: {} = {}: must be one of {}", origin_, dotted(path_, key), toml_string(name),
           choice_list(choices));
    }
    value = it->value;
  }

  void grains(std::string_view key, std::vector<ExplicitGrain>& grains, const Spec&) {
    const toml::node* node = find(key);
    if (!node) return;
    const std::string path = dotted(path_, key);
    const toml::array* array = node->as_array();
    if (!array || (!array->empty() && !array->is_array_of_tables())) {
      type_error(key, fmt::format("[[{}]] tables", path), *node);
    }
    grains.clear();
    for (std::size_t i = 0; i < array->size(); ++i) {
      Reader reader(origin_, indexed(path, i), fmt::format("in [[{}]]", path),
                    (*array)[i].as_table());
      ExplicitGrain grain;
      fields(reader, grain);
      reader.finish();
      grains.push_back(grain);
    }
  }

  void finish() const {
    if (!table_) return;
    for (auto&& [key, node] : *table_) {
      if (std::ranges::find(known_, key.str()) != known_.end()) continue;
      const std::string name = dotted(path_, key.str());
      const std::string what = path_.empty() && node.is_table() ? fmt::format("table [{}]", name)
                                                                : fmt::format("key '{}'", name);
      config_fail("{}: unknown {} (allowed {}: {})", origin_, what, where_, fmt::join(known_, ", "));
    }
  }

 private:
  const toml::node* find(std::string_view key) {
    known_.emplace_back(key);
    return table_ ? table_->get(key) : nullptr;
  }

  [[noreturn]] void type_error(std::string_view key, std::string_view expected,
                               const toml::node& node) const {
    config_fail("{}: {}: expected {}, got {}{}", origin_, dotted(path_, key), expected,
         type_name(node.type()), shown_value(node));
  }

  void read(std::string_view key, const toml::node& node, real& value) const {
    if (const auto* i = node.as_integer()) {
      value = static_cast<real>(i->get());
    } else if (const auto* f = node.as_floating_point()) {
      value = f->get();
    } else {
      type_error(key, "a number", node);
    }
  }

  template <std::integral T>
  void read(std::string_view key, const toml::node& node, T& value) const {
    const auto* i = node.as_integer();
    if (!i) type_error(key, "an integer", node);
    const std::int64_t v = i->get();
    if (std::cmp_less(v, std::numeric_limits<T>::min())) {
      config_fail("{}: {} = {}: must be >= {}", origin_, dotted(path_, key), v,
           std::numeric_limits<T>::min());
    }
    if (std::cmp_greater(v, std::numeric_limits<T>::max())) {
      config_fail("{}: {} = {}: must be <= {}", origin_, dotted(path_, key), v,
           std::numeric_limits<T>::max());
    }
    value = static_cast<T>(v);
  }

  void read(std::string_view key, const toml::node& node, bool& value) const {
    const auto* b = node.as_boolean();
    if (!b) type_error(key, "true or false", node);
    value = b->get();
  }

  void read(std::string_view key, const toml::node& node, std::string& value) const {
    const auto* s = node.as_string();
    if (!s) type_error(key, "a string", node);
    value = s->get();
  }

  void read(std::string_view key, const toml::node& node, std::vector<std::uint64_t>& ids) const {
    const auto* array = node.as_array();
    if (!array) type_error(key, "an array of integers", node);
    ids.assign(array->size(), 0);
    for (std::size_t i = 0; i < array->size(); ++i) read(indexed(key, i), (*array)[i], ids[i]);
  }

  const std::string& origin_;
  std::string path_;
  std::string where_;
  const toml::table* table_;
  std::vector<std::string> known_;
};

}  // namespace

toml::table parse_toml(const std::string& text, const std::string& origin) {
  try {
    return toml::parse(std::string_view(text), std::string_view(origin));
  } catch (const toml::parse_error& e) {
    const toml::source_position& at = e.source().begin;
    config_fail("{}: TOML syntax error at line {}, column {}: {}", origin, at.line, at.column,
         e.description());
  }
}

namespace {

// kt and gamma_t follow the kn and gamma_n of the file unless they are given themselves.
void derive_tangential_defaults(const toml::table& root, ContactConfig& c) {
  const toml::table* contact = root["contact"].as_table();
  if (!contact || !contact->contains("kt")) c.kt = c.kn * 2 / 7;
  if (!contact || !contact->contains("gamma_t")) c.gamma_t = c.gamma_n / 2;
}

// The physical setting of a preset; nullptr for "none".
const PhysicalSetting* preset_setting(WindPreset preset) {
  switch (preset) {
    case WindPreset::earth:
      return &kEarth;
    case WindPreset::mars:
      return &kMars;
    case WindPreset::none:
      break;
  }
  return nullptr;
}

// Whether `value` is the preset's value (false for NaN).
bool matches_preset(real value, real preset_value) {
  return std::fabs(value - preset_value) <= 1e-9 * preset_value;
}

// u_star's default applies only when no other forcing is given; a preset sets s and R, and an
// explicit value that disagrees with it is a contradiction.
void derive_wind_defaults(const toml::table& root, const std::string& origin, WindConfig& w) {
  const toml::table* wind = root["wind"].as_table();
  const bool has = wind != nullptr;
  if (has && !wind->contains("u_star") &&
      (wind->contains("shields") || wind->contains("u_star_over_threshold")))
    w.u_star = 0;
  const PhysicalSetting* setting = preset_setting(w.preset);
  if (!setting) return;
  const PhysicalSetting& ps = *setting;
  auto take = [&](const char* key, real& value, real preset_value) {
    if (has && wind->contains(key) && !matches_preset(value, preset_value))
      config_fail("{}: wind.{} = {} contradicts wind.preset = \"{}\", which sets it to {}; remove one of them",
           origin, key, value, ps.name, preset_value);
    value = preset_value;
  };
  take("density_ratio", w.density_ratio, ps.density_ratio());
  take("reynolds", w.reynolds, ps.reynolds());
}

// ------------------------------------------------------------------------------------------------
// Files.

}  // namespace

// The whole file; a missing, unreadable or non-regular file is a ConfigError that names it.
std::string toml_text(const toml::table& t, std::string_view header) {
  std::ostringstream out;
  std::size_t start = 0;
  while (start < header.size()) {
    const std::size_t end = std::min(header.find('\n', start), header.size());
    out << "# " << header.substr(start, end - start) << '\n';
    start = end + 1;
  }
  out << t << '\n';
  return out.str();
}

toml::array toml_pair(double a, double b) { return toml::array{a, b}; }

std::string read_text_file(const fs::path& path, std::string_view context) {
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (status.type() == fs::file_type::not_found) {
    config_fail("{}{}: cannot read: no such file", context, path.string());
  }
  if (ec) config_fail("{}{}: cannot read: {}", context, path.string(), ec.message());
  if (fs::is_directory(status)) {
    config_fail("{}{}: cannot read: it is a directory, not a file", context, path.string());
  }
  if (!fs::is_regular_file(status)) {
    // A FIFO would block, /dev/zero would never end: only regular files are configurations.
    config_fail("{}{}: cannot read: not a regular file", context, path.string());
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) config_fail("{}{}: cannot read: {}", context, path.string(), std::strerror(errno));
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) config_fail("{}{}: cannot read: read error", context, path.string());
  return text.str();
}

namespace {

// Paths in the configuration are stored absolute, so that the effective configuration written
// anywhere (to_toml) still points at the same files.
std::string resolve(const std::string& path, const std::string& base_dir) {
  return fs::absolute(fs::path(base_dir) / path).lexically_normal().string();
}

// ------------------------------------------------------------------------------------------------
// The CSV file of explicit grains.

constexpr std::array<std::string_view, 3> kRequiredColumns{"diameter", "x", "z"};

std::string_view trim(std::string_view s) {
  const auto first = s.find_first_not_of(" \t\r");
  if (first == std::string_view::npos) return {};
  return s.substr(first, s.find_last_not_of(" \t\r") - first + 1);
}

std::vector<std::string_view> split_cells(std::string_view line) {
  std::vector<std::string_view> cells;
  for (std::size_t start = 0;;) {
    const std::size_t comma = line.find(',', start);
    cells.push_back(trim(line.substr(start, comma - start)));
    if (comma == std::string_view::npos) return cells;
    start = comma + 1;
  }
}

// The names of a struct's keys, with their units.
struct KeyLister {
  std::vector<std::string> keys;
  std::vector<std::string> units;
  template <class T>
  void field(std::string_view key, const T&, const Spec& spec) {
    keys.emplace_back(key);
    units.emplace_back(spec.unit);
  }
};

KeyLister grain_keys() {
  KeyLister lister;
  const ExplicitGrain grain;
  fields(lister, grain);
  return lister;
}

std::optional<std::string> bound_error(double x, const Bound& bound) {
  if (!std::isfinite(x)) return "must be a finite number";
  if (!bound.admits(x)) return bound.describe();
  return std::nullopt;
}

// Sets the field named `column` of a grain from the text of one CSV cell; `error` says why not.
class CellSetter {
 public:
  CellSetter(std::string_view column, std::string_view cell) : column_(column), cell_(cell) {}

  void field(std::string_view key, real& value, const Spec& spec) {
    if (key != column_) return;
    const char* end = cell_.data() + cell_.size();
    const auto [ptr, ec] = std::from_chars(cell_.data(), end, value);
    if (cell_.empty() || ec != std::errc() || ptr != end) {
      error = fmt::format("{} = {}: expected a number", column_, toml_string(cell_));
    } else if (auto why = bound_error(value, spec.bound)) {
      error = fmt::format("{} = {}: {}", column_, cell_, *why);
    }
  }

  void field(std::string_view key, bool& value, const Spec&) {
    if (key != column_) return;
    if (cell_ == "1" || cell_ == "true") {
      value = true;
    } else if (cell_ == "0" || cell_ == "false") {
      value = false;
    } else {
      error = fmt::format("{} = {}: expected 0, 1, true or false", column_, toml_string(cell_));
    }
  }

  std::optional<std::string> error;

 private:
  std::string_view column_;
  std::string_view cell_;
};

std::vector<std::string> check_csv_header(const std::vector<std::string_view>& columns,
                                          const std::string& where) {
  const std::vector<std::string> allowed = grain_keys().keys;
  for (std::size_t i = 0; i < columns.size(); ++i) {
    if (std::ranges::find(allowed, columns[i]) == allowed.end()) {
      config_fail("{}: unknown column {} (allowed: {})", where, toml_string(columns[i]),
           fmt::join(allowed, ", "));
    }
    if (std::ranges::find(columns.begin(), columns.begin() + i, columns[i]) !=
        columns.begin() + i) {
      config_fail("{}: column {} appears twice", where, toml_string(columns[i]));
    }
  }
  for (const std::string_view required : kRequiredColumns) {
    if (std::ranges::find(columns, required) == columns.end()) {
      config_fail("{}: missing column {} (required: {}; allowed: {})", where, toml_string(required),
           fmt::join(kRequiredColumns, ", "), fmt::join(allowed, ", "));
    }
  }
  return {columns.begin(), columns.end()};
}

// A header line naming columns among the grain keys, then one grain per line. Blank lines and
// lines starting with '#' are skipped. Messages start with "<name>:<line>:".
std::vector<ExplicitGrain> parse_grain_csv(const std::string& text, const std::string& name) {
  std::vector<std::string> columns;
  std::vector<ExplicitGrain> grains;
  std::istringstream in(text);
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    const std::string_view content = trim(line);
    if (content.empty() || content.front() == '#') continue;
    const std::string where = fmt::format("{}:{}", name, number);
    const std::vector<std::string_view> cells = split_cells(content);
    if (columns.empty()) {
      columns = check_csv_header(cells, where);
      continue;
    }
    if (cells.size() != columns.size()) {
      config_fail("{}: {} values, expected {} (columns: {})", where, cells.size(), columns.size(),
           fmt::join(columns, ", "));
    }
    ExplicitGrain grain;
    for (std::size_t i = 0; i < cells.size(); ++i) {
      CellSetter setter(columns[i], cells[i]);
      fields(setter, grain);
      if (setter.error) config_fail("{}: {}", where, *setter.error);
    }
    grains.push_back(grain);
  }
  if (columns.empty()) {
    config_fail("{}: empty: expected a header line naming columns among {}", name,
         fmt::join(grain_keys().keys, ", "));
  }
  return grains;
}

// Appends the grains of bed.csv to the inline ones and empties bed.csv (they are read once).
void load_csv_grains(BedConfig& bed, const std::string& origin, const std::string& base_dir) {
  if (bed.csv.empty()) return;
  const std::string path = resolve(bed.csv, base_dir);
  const std::string context = fmt::format("{}: bed.csv = {}: ", origin, toml_string(bed.csv));
  const std::vector<ExplicitGrain> rows = parse_grain_csv(read_text_file(path, context), path);
  bed.grains.insert(bed.grains.end(), rows.begin(), rows.end());
  bed.csv.clear();
}

// ------------------------------------------------------------------------------------------------
// validate: the bound of every key, then the contradictions between keys.

// Checks every number of a Config against the bound in its `fields` list, whatever built it.
class RangeChecker {
 public:
  explicit RangeChecker(std::string path) : path_(std::move(path)) {}

  template <class S>
  void section(std::string_view key, const S& s) {
    RangeChecker checker(dotted(path_, key));
    fields(checker, s);
  }

  template <class T>
  void field(std::string_view key, const T& value, const Spec& spec) {
    if constexpr (std::is_arithmetic_v<T> && !std::is_same_v<T, bool>) {
      if (auto why = bound_error(static_cast<double>(value), spec.bound)) {
        config_fail("{} = {}: {}", dotted(path_, key), value, *why);
      }
      if constexpr (std::is_integral_v<T>) {
        if (std::cmp_greater(value, std::numeric_limits<std::int64_t>::max())) {
          config_fail("{} = {}: must be <= {} (the largest TOML integer)", dotted(path_, key), value,
               std::numeric_limits<std::int64_t>::max());
        }
      }
    }
  }

  template <class T, class U, std::size_t N>
  void choice(std::string_view key, const T& value, const std::array<Choice<U>, N>& choices,
              const Spec&) {
    if (std::ranges::find(choices, U(value), &Choice<U>::value) == choices.end()) {
      config_fail("{} = {}: must be one of {}", dotted(path_, key),
           toml_string(choice_name(value, choices)), choice_list(choices));
    }
  }

  void grains(std::string_view key, const std::vector<ExplicitGrain>& grains, const Spec&) {
    for (std::size_t i = 0; i < grains.size(); ++i) {
      RangeChecker checker(indexed(dotted(path_, key), i));
      fields(checker, grains[i]);
    }
  }

 private:
  std::string path_;
};

std::string describe_grain(const std::vector<ExplicitGrain>& grains, std::size_t i) {
  const ExplicitGrain& g = grains[i];
  return fmt::format("bed.grain[{}] (diameter = {}, x = {}, z = {})", i, g.diameter, g.x, g.z);
}

void check_grain_size(const GrainSizeConfig& g) {
  if (g.diameter_min > g.diameter_max) {
    config_fail("grain_size.diameter_min = {} is larger than grain_size.diameter_max = {}", g.diameter_min,
         g.diameter_max);
  }
  if (g.distribution == "mono" && g.diameter_min != g.diameter_max) {
    config_fail(
        "grain_size.distribution = \"mono\" needs grain_size.diameter_min == "
        "grain_size.diameter_max (the one diameter), got {} and {}",
        g.diameter_min, g.diameter_max);
  }
}

void check_bed_source(const BedConfig& b) {
  if (b.source == BedSource::pour && b.count < 1) {
    config_fail("bed.count = {}: must be >= 1 when bed.source = \"pour\"", b.count);
  }
  if (b.source == BedSource::file && b.file.empty()) {
    config_fail("bed.source = \"file\" needs bed.file, the bed file to load (bed.file = \"\")");
  }
  if (b.source == BedSource::grains && b.grains.empty()) {
    config_fail("bed.source = \"grains\" needs at least one grain: add [[bed.grain]] tables or bed.csv");
  }
  if (b.source != BedSource::grains && !b.grains.empty()) {
    config_fail(
        "bed.source = {} ignores explicit grains ({} given as [[bed.grain]] or in bed.csv): set "
        "bed.source = \"grains\" or remove them",
        toml_string(choice_name(b.source, kSources)), b.grains.size());
  }
  if (b.shape == BedShape::sine && !(b.amplitude > 0)) {
    config_fail("bed.shape = \"sine\" needs bed.amplitude > 0, got bed.amplitude = {}", b.amplitude);
  }
}

// The largest grain the run will hold, and the key that sets it: the size distribution, unless
// the grains are listed explicitly and no floor is added.
std::pair<real, std::string> largest_grain(const Config& cfg) {
  std::pair<real, std::string> largest{cfg.grain_size.diameter_max, "grain_size.diameter_max"};
  if (cfg.bed.source != BedSource::grains) return largest;
  if (!cfg.bed.include_floor) largest = {0, ""};
  for (std::size_t i = 0; i < cfg.bed.grains.size(); ++i) {
    if (cfg.bed.grains[i].diameter > largest.first) {
      largest = {cfg.bed.grains[i].diameter, fmt::format("bed.grain[{}].diameter", i)};
    }
  }
  return largest;
}

// The damping ratio of two grains of diameter d (m_eff = 1/2) under the fixed gamma_n.
real mean_pair_damping_ratio(const ContactConfig& c) { return c.gamma_n / (2 * std::sqrt(c.kn * real(0.5))); }

// The restitution a damping ratio can give: below 1, above that of critical damping.
void check_contact(const ContactConfig& c) {
  if (c.damping != DampingKind::restitution) {
    if (c.restitution != 0)
      config_fail("contact.restitution = {} is used with contact.damping = \"restitution\" only (it is \"fixed\": "
                  "gamma_n and gamma_t set the damping)", c.restitution);
    return;
  }
  const real lowest = clamped_restitution(real(1) - real(1e-9));
  if (c.restitution != 0 && !(c.restitution > lowest && c.restitution < 1))
    config_fail("contact.restitution = {} must lie in ({:.4f}, 1): above the restitution of critical damping, below "
                "an elastic impact", c.restitution, lowest);
  if (c.restitution == 0 && !(mean_pair_damping_ratio(c) < 1))
    config_fail("contact.restitution = 0 takes the restitution of two grains of diameter d under contact.gamma_n = {}, "
                "which overdamps them (critical damping 2 sqrt(kn / 2) = {:.4g}): give contact.restitution",
                c.gamma_n, 2 * std::sqrt(c.kn * real(0.5)));
}

}  // namespace

real contact_damping_ratio(const ContactConfig& c) {
  if (c.damping != DampingKind::restitution) return 0;
  const real e = c.restitution > 0 ? c.restitution : clamped_restitution(mean_pair_damping_ratio(c));
  return damping_ratio_for_restitution(e);
}

real pair_gamma_n(const ContactConfig& c, real m_eff) {
  const real zeta = contact_damping_ratio(c);
  return zeta > 0 ? 2 * zeta * std::sqrt(c.kn * m_eff) : c.gamma_n;
}

namespace {

void check_quiescent(const QuiescentConfig& q) {
  if (q.enabled && !(q.wake_depth < q.hold_depth))
    config_fail("quiescent.wake_depth = {} must be below quiescent.hold_depth = {}: a grain held at the one depth "
                "would wake at once",
                q.wake_depth, q.hold_depth);
}

void check_box(const Config& cfg) {
  // (Per-grain skins up to neighbor.skin_max are narrowed to what the box holds: make_sim_params.)
  const auto [diameter, key] = largest_grain(cfg);
  const real skin = cfg.neighbor.skin;
  const real needed = 3 * (diameter + skin);
  if (cfg.domain.lx < needed) {
    config_fail(
        "domain.lx = {} is too small: the neighbour cell grid needs 3 columns of ({} + "
        "neighbor.skin) = 3 * ({} + {}) = {:.6g}",
        cfg.domain.lx, key, diameter, skin, needed);
  }
}

// <D^3> of the size distribution (uniform in diameter, or one diameter).
real mean_cubed_diameter(const GrainSizeConfig& g) {
  const real a = g.diameter_min;
  const real b = g.diameter_max;
  if (a == b) return a * a * a;
  return (b * b * b * b - a * a * a * a) / (4 * (b - a));
}

void check_poured_bed_fits(const Config& cfg) {
  if (cfg.bed.source != BedSource::pour) return;
  constexpr real kLooseVolumeFraction = 0.55;  // a loose quasi-2D packing (0.55-0.58 for these sizes: docs/beds.md)
  const real grain_volume = std::numbers::pi / 6 * mean_cubed_diameter(cfg.grain_size);
  const real depth =
      static_cast<real>(cfg.bed.count) * grain_volume / (kLooseVolumeFraction * cfg.domain.lx * kBoxThickness);
  if (!(depth < cfg.domain.height / 2)) {
    config_fail(
        "bed.count = {} grains (mean volume {:.4g} d^3) make a bed about {:.4g} d deep at "
        "volume fraction {} over domain.lx = {}, not below half of domain.height = {}: lower "
        "bed.count or raise domain.height",
        cfg.bed.count, grain_volume, depth, kLooseVolumeFraction, cfg.domain.lx, cfg.domain.height);
  }
}

void check_grains_inside(const Config& cfg) {
  const std::vector<ExplicitGrain>& grains = cfg.bed.grains;
  for (std::size_t i = 0; i < grains.size(); ++i) {
    const ExplicitGrain& g = grains[i];
    if (!(g.x >= 0 && g.x < cfg.domain.lx)) {
      config_fail("{}: x = {} must be in [0, domain.lx = {})", describe_grain(grains, i), g.x,
           cfg.domain.lx);
    }
    if (g.z - g.diameter / 2 < 0) {
      config_fail("{}: z - diameter/2 = {} must be >= 0 (the floor)", describe_grain(grains, i),
           g.z - g.diameter / 2);
    }
    if (g.z + g.diameter / 2 > cfg.domain.height) {
      config_fail("{}: z + diameter/2 = {} must be <= domain.height = {}", describe_grain(grains, i),
           g.z + g.diameter / 2, cfg.domain.height);
    }
  }
}

void check_overlap(const std::vector<ExplicitGrain>& grains, std::size_t i, std::size_t j,
                   real dx) {
  const ExplicitGrain& a = grains[i];
  const ExplicitGrain& b = grains[j];
  if (a.fixed && b.fixed) return;  // glued grains never move: their overlap exerts no force
  const real overlap = (a.diameter + b.diameter) / 2 - std::hypot(dx, b.z - a.z);
  const real allowed = 0.1 * std::min(a.diameter, b.diameter);
  if (overlap > allowed) {
    config_fail("{} and {} overlap by {:.6g} d, more than 10 % of the smaller diameter ({:.6g} d)",
         describe_grain(grains, std::min(i, j)), describe_grain(grains, std::max(i, j)), overlap,
         allowed);
  }
}

// Sweeps the grains in order of x (periodic): two grains can only overlap when their distance
// along x is below the largest diameter. Needs every x in [0, lx) and lx above 3 diameters.
void check_grain_overlaps(const std::vector<ExplicitGrain>& grains, real lx) {
  const std::size_t n = grains.size();
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::ranges::sort(order, {}, [&](std::size_t i) { return grains[i].x; });
  real reach = 0;
  for (const ExplicitGrain& g : grains) reach = std::max(reach, g.diameter);
  for (std::size_t a = 0; a < n; ++a) {
    for (std::size_t step = 1; step < n; ++step) {
      const std::size_t b = (a + step) % n;
      const real dx = grains[order[b]].x - grains[order[a]].x + (a + step >= n ? lx : 0);
      if (dx >= reach) break;
      check_overlap(grains, order[a], order[b], dx);
    }
  }
}

void check_wind(const WindConfig& w) {
  if (!w.enabled) return;
  const int given = (w.u_star > 0) + (w.shields > 0) + (w.u_star_over_threshold > 0);
  if (given != 1)
    config_fail("wind: give exactly one of wind.u_star, wind.shields, wind.u_star_over_threshold "
         "(got u_star = {}, shields = {}, u_star_over_threshold = {})",
         w.u_star, w.shields, w.u_star_over_threshold);
  if (w.u_star_over_threshold > 0 && w.u_threshold <= 0)
    config_fail("wind.u_star_over_threshold = {} needs wind.u_threshold > 0, the threshold shear velocity "
         "in sqrt(g d) (got {})", w.u_star_over_threshold, w.u_threshold);
  if ((w.spin_up_u_star > 0) != (w.spin_up_time > 0))
    config_fail("wind.spin_up_u_star = {} and wind.spin_up_time = {}: give both (a spin-up) or neither", w.spin_up_u_star,
         w.spin_up_time);
  if (w.spin_up_time > 0 && w.ramp_time > 0)
    config_fail("wind.spin_up_time = {} and wind.ramp_time = {}: a spin-up starts at full strength, a ramp from 0; "
         "choose one", w.spin_up_time, w.ramp_time);
}

// A Config built in code must agree with its preset too (parse_config sets the preset's values).
void check_preset(const WindConfig& w) {
  const PhysicalSetting* ps = preset_setting(w.preset);
  if (!ps) return;
  auto check = [&](const char* key, real value, real preset_value) {
    if (!matches_preset(value, preset_value))
      config_fail("wind.{} = {} contradicts wind.preset = \"{}\", which sets it to {}; remove one of them",
           key, value, ps->name, preset_value);
  };
  check("density_ratio", w.density_ratio, ps->density_ratio());
  check("reynolds", w.reynolds, ps->reynolds());
}

void check_track(const OutputConfig& output) {
  std::unordered_map<std::uint64_t, std::size_t> first;
  for (std::size_t i = 0; i < output.track.size(); ++i) {
    const auto [it, fresh] = first.emplace(output.track[i], i);
    if (!fresh) {
      config_fail("output.track lists grain id {} twice (output.track[{}] and output.track[{}])",
           output.track[i], it->second, i);
    }
  }
}

// ------------------------------------------------------------------------------------------------
// Writing TOML.

std::string format_value(real x) {
  std::string s = fmt::format("{}", x);
  if (s.find_first_of(".en") == std::string::npos) s += ".0";  // a float, not an integer
  return s;
}
std::string format_value(bool b) {
  return b ? "true" : "false";
}
std::string format_value(const std::string& s) {
  return toml_string(s);
}
std::string format_value(const std::vector<std::uint64_t>& ids) {
  return fmt::format("[{}]", fmt::join(ids, ", "));
}
template <std::integral T>
std::string format_value(T i) {
  return fmt::format("{}", i);
}

// Writes a struct through its `fields` list: a comment with the unit above each key; sub-tables
// ([[bed.grain]]) after the keys of their table.
class Writer {
 public:
  explicit Writer(std::string path, bool comments = true)
      : path_(std::move(path)), comments_(comments) {}

  template <class S>
  void section(std::string_view key, const S& s) {
    Writer writer(dotted(path_, key));
    fields(writer, s);
    text_ += fmt::format("\n[{}]\n{}{}", writer.path_, writer.text_, writer.tables_);
  }

  template <class T>
  void field(std::string_view key, const T& value, const Spec& spec) {
    put(key, format_value(value), spec);
  }

  template <class T, class U, std::size_t N>
  void choice(std::string_view key, const T& value, const std::array<Choice<U>, N>& choices,
              const Spec& spec) {
    put(key, toml_string(choice_name(value, choices)), spec);
  }

  void grains(std::string_view key, const std::vector<ExplicitGrain>& grains, const Spec& spec) {
    const std::string path = dotted(path_, key);
    const KeyLister keys = grain_keys();
    std::vector<std::string> units;
    for (std::size_t i = 0; i < keys.keys.size(); ++i) {
      units.push_back(fmt::format("{} [{}]", keys.keys[i], keys.units[i]));
    }
    tables_ += fmt::format("\n# [[{}]]: {}: {} of them\n# keys: {}\n", path, spec.doc,
                           grains.size(), fmt::join(units, ", "));
    for (const ExplicitGrain& grain : grains) {
      Writer writer(path, false);
      fields(writer, grain);
      tables_ += fmt::format("[[{}]]\n{}", path, writer.text_);
    }
  }

  const std::string& text() const { return text_; }

 private:
  void put(std::string_view key, const std::string& value, const Spec& spec) {
    if (comments_) text_ += fmt::format("# [{}] {}\n", spec.unit, spec.doc);
    text_ += fmt::format("{} = {}\n", key, value);
  }

  std::string path_;
  bool comments_;
  std::string text_;
  std::string tables_;
};

}  // namespace

// ------------------------------------------------------------------------------------------------

Config parse_config(const std::string& toml_text, const std::string& origin,
                    const std::string& base_dir) {
  const toml::table root = parse_toml(toml_text, origin);
  Config cfg;
  Reader reader(origin, "", "at the top level", &root);
  fields(reader, cfg);
  reader.finish();
  derive_tangential_defaults(root, cfg.contact);
  derive_wind_defaults(root, origin, cfg.wind);
  if (!cfg.wind.threshold_file.empty()) {
    if (cfg.wind.u_threshold > 0)
      config_fail("{}: give wind.u_threshold or wind.threshold_file, not both", origin);
    cfg.wind.u_threshold =
        read_threshold(resolve(cfg.wind.threshold_file, base_dir), cfg.wind.density_ratio, cfg.wind.reynolds);
    cfg.wind.threshold_file.clear();
  }
  if (!cfg.bed.file.empty()) cfg.bed.file = resolve(cfg.bed.file, base_dir);
  load_csv_grains(cfg.bed, origin, base_dir);
  try {
    validate(cfg);
  } catch (const ConfigError& e) {
    throw ConfigError(fmt::format("{}: {}", origin, e.what()));
  }
  return cfg;
}

Config load_config_file(const std::string& path) {
  const std::string text = read_text_file(path, "");
  const fs::path parent = fs::path(path).parent_path();
  return parse_config(text, path, parent.empty() ? "." : parent.string());
}

void check_diagnostics(const DiagnosticsConfig& d) {
  if (!(d.level_max >= d.level_min))
    config_fail("diagnostics.level_max = {} is below diagnostics.level_min = {}", d.level_max, d.level_min);
  const double levels = (d.level_max - d.level_min) / d.level_step + 1;
  if (levels > 1000)
    config_fail("diagnostics: {:.0f} hop levels from level_min = {} to level_max = {} every level_step = {} "
         "(at most 1000)", levels, d.level_min, d.level_max, d.level_step);
}

void check_time_step(const Config& cfg, real contact_time, std::string_view of) {
  if (cfg.time.dt > 0 && contact_time > 0 && cfg.time.dt > contact_time)
    config_fail("time.dt = {} is longer than the contact time of {} (t_c = {:.4g} sqrt(d/g), from contact.kn "
                "and gamma_n): a contact would not last one step; leave time.dt = 0 for dt = t_c / "
                "time.steps_per_contact ({} now), or give a dt well below t_c",
                cfg.time.dt, of, contact_time, cfg.time.steps_per_contact);
}

void validate(const Config& cfg) {
  RangeChecker ranges("");
  fields(ranges, cfg);
  check_grain_size(cfg.grain_size);
  check_bed_source(cfg.bed);
  check_box(cfg);
  check_contact(cfg.contact);
  check_quiescent(cfg.quiescent);
  check_poured_bed_fits(cfg);
  check_grains_inside(cfg);
  check_grain_overlaps(cfg.bed.grains, cfg.domain.lx);
  check_preset(cfg.wind);
  check_wind(cfg.wind);
  check_track(cfg.output);
  check_diagnostics(cfg.diagnostics);
  // The lightest grains the size distribution allows (a bed file's or explicit grains' own sizes
  // are checked again when the grains are known: setup/params, choose_time_step).
  const real m = std::pow(cfg.grain_size.diameter_min, 3);
  check_time_step(cfg, binary_contact_time(cfg.contact.kn, pair_gamma_n(cfg.contact, m / 2), m / 2),
                  "two grains of grain_size.diameter_min");
}

std::string to_toml(const Config& cfg) {
  Config effective = cfg;
  effective.bed.csv.clear();  // its grains are written as [[bed.grain]]: read them once
  Writer writer("");
  fields(writer, effective);
  return "# ripples: the effective configuration (docs/config.md). Units: length d (mean grain\n"
         "# diameter), time sqrt(d/g), velocity sqrt(g d), mass m (a grain of diameter d).\n" +
         writer.text();
}

}  // namespace ripples
