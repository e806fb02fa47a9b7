#include "ripples/setup/params.hpp"
#include "ripples/run/run.hpp"

#include "ripples/config/toml_file.hpp"

#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <sstream>
#include <unordered_map>

#ifdef _OPENMP
#include <omp.h>
#endif

#include <fmt/format.h>

#include "ripples/analysis/bed_profile.hpp"
#include "ripples/analysis/transport.hpp"
#include "ripples/io/checkpoint.hpp"
#include "ripples/io/h5.hpp"
#include "ripples/io/run_output.hpp"
#include "ripples/setup/bed.hpp"
#include "ripples/run/faults.hpp"
#include "ripples/run/progress.hpp"
#include "ripples/engine/simulation.hpp"
#include "ripples/run/wind_output.hpp"
#include "ripples/run/bed_output.hpp"
#include "ripples/run/transport_output.hpp"
#include "ripples/parallel/mpi_session.hpp"
#include "ripples/version.hpp"

namespace ripples {

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

constexpr const char* kCheckpointName = "checkpoint.h5";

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

// Writes a text file through a temporary file and a rename (a reader sees the old or the new one).
void write_text_file(const fs::path& path, const std::string& text) {
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream f(tmp);
    f << text;
    f.close();
    if (!f) throw IoError(fmt::format("cannot write {}", tmp.string()));
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) throw IoError(fmt::format("cannot rename {} to {}: {}", tmp.string(), path.string(), ec.message()));
}

Bed build_initial(const Config& cfg, const RunHooks& hooks = {}) {
  ProgressMeter meter("settle", hooks.progress_lines ? cfg.output.progress_interval : 0);
  auto progress = [&](const Simulation& sim) {
    meter.update(sim.time(), 0, sim.step_count(), sim.grains().size());
    if (hooks.while_settling) hooks.while_settling();
  };
  SettleReport rep;
  Bed bed = initial_bed(cfg, progress, &rep);
  if (cfg.bed.source == BedSource::pour && world_rank() == 0)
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

int thread_count() {
#ifdef _OPENMP
  return omp_get_max_threads();
#else
  return 1;
#endif
}

// ---- SIGINT and SIGTERM: a flag read at the end of every step. SA_RESETHAND: a second signal
// takes its default action (a second Ctrl-C stops at once; the last complete checkpoint stays).
std::atomic<int> g_stop_signal{0};
static_assert(std::atomic<int>::is_always_lock_free);

extern "C" void on_stop_signal(int sig) { g_stop_signal.store(sig, std::memory_order_relaxed); }

class StopSignals {
 public:
  StopSignals() {
    g_stop_signal.store(0);
    struct sigaction sa {};
    sa.sa_handler = on_stop_signal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESETHAND;
    // A signal the process was started ignoring stays ignored (the convention: a shell starts
    // background jobs with SIGINT ignored, nohup with SIGHUP).
    sigaction(SIGINT, nullptr, &old_int_);
    sigaction(SIGTERM, nullptr, &old_term_);
    if (old_int_.sa_handler != SIG_IGN) sigaction(SIGINT, &sa, nullptr);
    if (old_term_.sa_handler != SIG_IGN) sigaction(SIGTERM, &sa, nullptr);
  }
  ~StopSignals() {
    sigaction(SIGINT, &old_int_, nullptr);
    sigaction(SIGTERM, &old_term_, nullptr);
  }
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;
  static int received() { return g_stop_signal.load(std::memory_order_relaxed); }

 private:
  struct sigaction old_int_ {}, old_term_ {};
};

const char* signal_name(int sig) { return sig == SIGINT ? "SIGINT" : sig == SIGTERM ? "SIGTERM" : "a signal"; }

// A part of the run with state of its own, saved in /parts/<name> of the checkpoint.
struct StatePart {
  std::string name;
  std::function<void(StateOut&)> save;
  std::function<void(const StateIn&)> load;
};
template <class T>
StatePart state_part(std::string name, T& part) {
  return {std::move(name), [&part](StateOut& s) { part.save_state(s); },
          [&part](const StateIn& s) { part.load_state(s); }};
}

// The first differing line of two TOML texts, for the message of a changed configuration.
std::string first_difference(const std::string& a, const std::string& b) {
  std::istringstream ia(a), ib(b);
  std::string la, lb, section;
  while (true) {
    const bool ga = static_cast<bool>(std::getline(ia, la)), gb = static_cast<bool>(std::getline(ib, lb));
    if (!ga && !gb) return "";
    if (!ga || !gb || la != lb)
      return fmt::format("{}now \"{}\", at the checkpoint \"{}\"", section.empty() ? "" : "in " + section + ": ",
                         ga ? la : "(end)", gb ? lb : "(end)");
    if (!la.empty() && la[0] == '[') section = la;
  }
}

// One run being stepped: the simulation, its output, the analyzers and the triggers.
class Driver {
 public:
  Driver(const Config& cfg, std::string dir, std::string toml, bool several_ranks)
      : cfg_(cfg),
        dir_(std::move(dir)),
        toml_(std::move(toml)),
        domain_(several_ranks ? make_domain() : nullptr),
        root_(world_rank() == 0) {
    res_.dir = dir_;
    res_.run_file = (fs::path(dir_) / "run.h5").string();
    res_.bed_file = (fs::path(dir_) / "bed.h5").string();
  }

  // A new run from the initial grains.
  void start(Bed bed) {
    const SimParams params = make_sim_params(cfg_, bed.grains);
    bed_ = initial_bed_measure(cfg_, bed.grains);
    grain_count_ = bed.grains.size();
    sim_ = std::make_unique<Simulation>(std::move(bed.grains), params, bed.springs, domain_);
    gather();
    if (root_) tracked_ = track_indices(cfg_, view_grains());  // after the constructor's first sort
    // The grains are scanned before the wind's first solve too, which fails on a grain that a bed
    // file's velocity throws out of the box (the fault names it; the failed solve would not).
    checker_.emplace(cfg_, *sim_);
    checker_->scan(*sim_);
    if (cfg_.wind.enabled) {
      sim_->enable_wind(wind_settings(cfg_.wind), bed_.phi_b, bed_.surface);
      const WindParams& w = sim_->wind()->params();
      if (root_)
        fmt::print(stderr, "[wind] s = {:.6g}, R = {:.4g}, u_* = {:.4g} sqrt(g d) (Shields {:.4g}), rho_f = {:.4g} m/d^3, "
                 "nu = {:.4g} d sqrt(g d), phi_b = {:.3f}, bed surface at {:.2f} d{}\n",
                 w.density_ratio, w.reynolds, w.u_star, w.shields(), w.rho_f(), w.nu(), bed_.phi_b, bed_.surface,
                 cfg_.wind.ramp_time > 0 ? fmt::format(", ramped over {} sqrt(d/g)", cfg_.wind.ramp_time)
                 : cfg_.wind.spin_up_time > 0
                     ? fmt::format(", after a spin-up at u_* = {:.4g} for {} sqrt(d/g)", cfg_.wind.spin_up_u_star,
                                   cfg_.wind.spin_up_time)
                     : "");
    }
    if (root_) out_ = std::make_unique<RunOutput>(res_.run_file, toml_, columns());
    make_analyzers(true);
    follow_reorders();
    checker_.emplace(cfg_, *sim_);
    checker_->scan(*sim_);
  }

  // A run continued from a checkpoint (read by the caller).
  void resume(const StateIn& root) {
    const StateIn simulation = root.group("simulation");
    const StateIn grains = simulation.group("grains");
    // dt from the configuration and the grains, as a new run computes it (checked against the
    // checkpoint's in the Simulation constructor).
    Grains probe;
    probe.radius = grains.get_reals("radius");
    probe.x.assign(probe.radius.size(), 0);  // size() counts x
    const SimParams params = make_sim_params(cfg_, probe);
    const WindSettings wind = wind_settings(cfg_.wind);
    grain_count_ = probe.size();
    sim_ = std::make_unique<Simulation>(simulation, params, cfg_.wind.enabled ? &wind : nullptr, domain_);
    gather();
    if (root_) tracked_ = track_indices(cfg_, view_grains());
    const StateIn parts = root.group("parts");
    const StateIn driver = parts.group("driver");
    bed_.phi_b = driver.get_real("phi_b");
    bed_.surface = driver.get_real("bed_surface");
    if (root_) out_ = std::make_unique<RunOutput>(res_.run_file, toml_, columns(), root.group("run_output"));
    make_analyzers(false);
    for (const StatePart& p : state_parts()) p.load(parts.group(p.name));
    // Several ranks see the grains in id order; the recorders' per-grain state was saved in the
    // order of the checkpoint's grains (a serial run's own order, when it wrote it).
    if (domain_ && root_) {
      const std::vector<std::uint64_t> saved = simulation.group("grains").get_uints("id");
      std::unordered_map<std::uint64_t, std::uint32_t> at;
      for (std::size_t k = 0; k < saved.size(); ++k) at[saved[k]] = static_cast<std::uint32_t>(k);
      std::vector<std::uint32_t> order(view_grains().size());
      bool identity = true;
      for (std::size_t k = 0; k < order.size(); ++k) {
        order[k] = at.at(view_grains().id[k]);
        identity &= order[k] == k;
      }
      if (!identity)
        for (const auto& a : analyzers_) a->reorder(order);
    }
    sim_->restore_collisions(simulation);  // (one rank; with a domain the constructor restored each rank's)
    follow_reorders();
    checker_.emplace(cfg_, *sim_);
    checker_->scan(*sim_);
    last_checkpoint_step_ = sim_->step_count();
    last_checkpoint_time_ = sim_->time();
  }

  // Steps to cfg.time.duration, or until SIGINT or SIGTERM.
  RunResult run(const RunHooks& hooks, bool resumed) {
    begin(hooks, resumed);
    advance(steps_total(), hooks);
    return finish();
  }

  // The steps of time.duration (the run's last step).
  std::uint64_t steps_total() const {
    return static_cast<std::uint64_t>(std::llround(cfg_.time.duration / sim_->params().dt));
  }

  // What comes before the first step: the run's header lines, the first progress line and, for a
  // new run, the first analysis and the checkpoint at t = 0.
  void begin(const RunHooks& hooks, bool resumed) {
    const real dt = sim_->params().dt;
    const std::uint64_t nsteps = steps_total();
    const std::size_t n_grains = grain_count_;
    const std::string ranks = domain_ ? fmt::format(" on {} ranks", domain_->ranks()) : "";
    if (root_ && resumed)
      fmt::print(stderr, "[resume] {} grains{}, dt = {:.4g} sqrt(d/g), from t = {:.6g} (step {}) to t = {} ({} steps)\n",
                 n_grains, ranks, dt, sim_->time(), sim_->step_count(), cfg_.time.duration, nsteps);
    if (root_ && !resumed)
      fmt::print(stderr, "[run] {} grains{}, dt = {:.4g} sqrt(d/g), {} steps to t = {}\n", n_grains, ranks, dt, nsteps,
                 cfg_.time.duration);
    if (root_ && cfg_.neighbor.skin_max > cfg_.neighbor.skin && sim_->params().skin_max < cfg_.neighbor.skin_max)
      fmt::print(stderr,
                 "[run] neighbor.skin_max = {} d narrowed to {:.4g} d: the cell grid needs 3 columns of (largest "
                 "grain + skin) in domain.lx = {}\n",
                 cfg_.neighbor.skin_max, sim_->params().skin_max, cfg_.domain.lx);
    meter_.emplace("run", hooks.progress_lines && root_ ? cfg_.output.progress_interval : 0);
    t0_ = Clock::now();
    last_wall_checkpoint_ = t0_;
    sim_->time_phases(true);  // (~0.1 us a step: the phase shares of the end-of-run line)
    meter_->update(sim_->time(), cfg_.time.duration, sim_->step_count(), n_grains);
    if (!resumed) {
      // (several ranks: what the analysis needs is gathered, the same on every rank at t = 0)
      if (domain_) recorded_outputs(kView | kSeries);
      else analyze(local_view());
      // The first checkpoint, at t = 0 (the time trigger advances past it).
      if (checkpoints_trigger_.due(sim_->time()) || cfg_.output.checkpoint_wall_interval > 0) checkpoint();
    }
  }

  // Steps until step `target` (at most steps_total()) or until SIGINT or SIGTERM; returns the
  // signal that stopped it (0: none).
  int advance(std::uint64_t target, const RunHooks& hooks) {
    target = std::min(target, steps_total());
    const std::size_t n_grains = grain_count_;
    const StopSignals signals;
    try {
      bool agreed_stop = false;  // (several ranks: a rank was signalled, said after each step)
      while (sim_->step_count() < target && !(domain_ ? agreed_stop : StopSignals::received() != 0)) {
        step();
        if (hooks.after_step) hooks.after_step(*sim_);
        checker_->after_step(*sim_);
        if (domain_) {
          agreed_stop = ranks_after_step();
          continue;
        }
        analyze(local_view());
        if (meter_->due()) meter_->update(sim_->time(), cfg_.time.duration, sim_->step_count(), n_grains, false, wind_note());
        if (checkpoint_due()) checkpoint();
      }
    } catch (const NumericalFault& e) {
      const std::string message =
          last_checkpoint_step_ == UINT64_MAX
              ? fmt::format("{} The run stopped before its first checkpoint (output.checkpoint_interval and "
                            "checkpoint_wall_interval are 0).", e.what())
              : fmt::format("{} The run stopped; its last checkpoint, at t = {:.6g} (step {}), is kept in {}", e.what(),
                            last_checkpoint_time_, last_checkpoint_step_, (fs::path(dir_) / kCheckpointName).string());
      // Several ranks: the others cannot see the fault and would wait for this rank for ever.
      if (domain_) stop_all_ranks(message);
      throw NumericalFault(message);
    }
    if (domain_) res_.stopped_by_signal = static_cast<int>(domain_->max(static_cast<real>(StopSignals::received())));
    else res_.stopped_by_signal = StopSignals::received();
    return res_.stopped_by_signal;
  }

  // After the last step (or a stop signal): the final checkpoint and, at the run's end, the
  // end-of-run output; the result with its closing lines.
  RunResult finish() {
    const std::size_t n_grains = grain_count_;
    // The state at the end (or at the signal) is checkpointed before the end-of-run output, so a
    // resumed run with a longer time.duration cuts that output off and writes it at its own end.
    if (last_checkpoint_step_ != sim_->step_count()) checkpoint();
    const real max_overlap = domain_ ? domain_->max(checker_->max_overlap_seen()) : checker_->max_overlap_seen();
    const std::string ranks_line = domain_ ? balance_line() : "";
    res_.steps = sim_->step_count();
    res_.sim_time = sim_->time();
    res_.max_overlap = max_overlap;
    if (res_.stopped_by_signal || sim_->step_count() < steps_total()) {
      if (!root_) return res_;
      out_->sync();
      if (res_.stopped_by_signal)
        fmt::print(stderr, "[run] stopped by {} at t = {:.6g} (step {})\n", signal_name(res_.stopped_by_signal),
                   sim_->time(), sim_->step_count());
      else
        fmt::print(stderr, "[run] stopped at t = {:.6g} (step {}), before time.duration = {}\n", sim_->time(),
                   sim_->step_count(), cfg_.time.duration);
    } else {
      gather();
      const ContactSprings springs = sim_->gathered_springs();
      if (!root_) return res_;
      meter_->update(sim_->time(), cfg_.time.duration, sim_->step_count(), n_grains, true, wind_note());
      if (cfg_.output.snapshot_interval > 0 && last_snapshot_step_ != sim_->step_count())
        out_->write_snapshot(sim_->step_count(), sim_->time(), view_grains());
      finish_analyzers(t0_, springs);
      out_->sync();
    }
    res_.wall_seconds = std::chrono::duration<double>(Clock::now() - t0_).count();
    // (several ranks: the largest overlap over the ranks, at the time rank 0 saw its own largest)
    fmt::print(stderr, "[run] largest overlap {:.4g} d (at t = {:.6g}; checks.max_overlap = {} d); {} checkpoints in "
               "{:.3g} s\n", max_overlap, checker_->max_overlap_time(), cfg_.checks.max_overlap,
               res_.checkpoints, res_.checkpoint_seconds);
    const PhaseTimes& ph = sim_->phase_times();
    if (ph.total() > 0 && res_.wall_seconds > 0) {
      auto pc = [&](double v) { return 100 * v / ph.total(); };
      fmt::print(stderr,
                 "[run] the steps took {:.3g} s ({:.1f} % of the wall time): integration {:.1f} %, neighbour lists "
                 "{:.1f} %, contacts {:.1f} %, fluid forces {:.1f} %, fluid {:.1f} %, quiescent bed {:.1f} %\n",
                 ph.total(), 100 * ph.total() / res_.wall_seconds, pc(ph.integrate), pc(ph.neighbor), pc(ph.contacts),
                 pc(ph.fluid_forces), pc(ph.fluid), pc(ph.quiescent));
    }
    if (!ranks_line.empty()) fmt::print(stderr, "{}\n", ranks_line);
    if (const QuiescentBed* q = sim_->quiescent())
      fmt::print(stderr,
                 "[quiescent] {} of {} free grains held at the end ({:.1f} %); since the start {} holds and {} wakes "
                 "({} touched by a moving grain, {} by a change of load, {} by depth), at {} of the {} neighbour "
                 "rebuilds ({} forced by a waiting wake)\n",
                 q->held_count(), sim_->grains().count_free(),
                 100.0 * static_cast<double>(q->held_count()) / static_cast<double>(sim_->grains().count_free()),
                 q->holds(), q->wakes(), q->wakes_touch(), q->wakes_load(), q->wakes_depth(), q->event_steps(), sim_->neighbors().build_count(), q->forced_rebuilds());
    return res_;
  }

  const Simulation& simulation() const { return *sim_; }
  real bed_phi_b() const { return bed_.phi_b; }

 private:
  // With the wind, the progress line's " | u_* ... | q_s ...", and once a warning when a wind
  // that has been at its own strength for 50 sqrt(d/g) has never moved sand: below the static
  // threshold a bed at rest never starts (docs/wind.md, "Starting transport"). "Never moved
  // sand": q_s stayed under 0.02 d sqrt(g d) at every progress line, 7 times less than the weakest
  // sustained transport measured (0.147 at u_* = 1.9 u_th, docs/scaling.md) and 5-20 times more
  // than the creep of a settling bed (1e-3 - 4e-3).
  // The progress line's tail: the quiescent bed's held share (with the option), then the wind's.
  std::string wind_note() {
    std::string held;
    if (const QuiescentBed* q = sim_->quiescent())
      held = fmt::format(" | held {:.0f} %", 100.0 * static_cast<double>(q->held_count()) /
                                                 static_cast<double>(std::max<std::size_t>(1, sim_->grains().count_free())));
    const Wind* w = sim_->wind();
    if (!w) return held;
    const real q = sediment_flux(view_grains(), cfg_.domain.lx, w->phi_b());
    const real settled = std::max(cfg_.wind.spin_up_time, cfg_.wind.ramp_time) + 50;
    max_q_ = std::max(max_q_, std::fabs(q));
    if (!warned_no_transport_ && max_q_ < 0.02 && sim_->time() - w->time_on() >= settled) {
      warned_no_transport_ = true;
      fmt::print(stderr, "[transport] warning: q_s = {:.2g} at t = {:.1f}: the wind (u_* = {:.4g}) has moved no sand. A bed "
                 "at rest does not start moving below the static threshold, well above u_th: give the run a "
                 "spin-up (wind.spin_up_u_star, wind.spin_up_time; docs/wind.md)\n", q, sim_->time(),
                 w->current_u_star());
    }
    return held + fmt::format(" | u_* {:.3g} | q_s {:.3g}", w->current_u_star(), q);
  }
  bool warned_no_transport_ = false;
  real max_q_ = 0;  // the largest |q_s| of the progress lines
  std::vector<std::string> columns() const {
    std::vector<std::string> c = {"time", "step", "kinetic_energy", "potential_energy", "elastic_energy",
                                  "contacts", "max_overlap"};
    if (cfg_.wind.enabled) {
      c.push_back("q_s");
      c.push_back("u_star");
    }
    return c;
  }

  // What keeps per-grain data by index follows the simulation's re-sorts (neighbor.sort_every).
  void follow_reorders() {
    if (domain_) return;  // (the analyzers see the grains in id order: RunView)
    sim_->on_reorder([this](std::span<const std::uint32_t> order) {
      if (!tracked_.empty()) tracked_ = track_indices(cfg_, sim_->grains());
      for (const auto& a : analyzers_) a->reorder(order);
    });
  }

  // The analyzers of this run, in the order they record and finish. A new diagnostic is one more
  // line here (run/analyzer.hpp).
  // Several ranks: they live on rank 0 only. fresh: a new run (a resumed one keeps the
  // collision log of its checkpoint).
  void make_analyzers(bool fresh) {
    const bool transport = cfg_.wind.enabled && cfg_.diagnostics.enabled;
    if (transport) {  // (the diagnostics' collision log, on every rank)
      sim_->log_collisions(cfg_.diagnostics.collision_speed);
      if (fresh) sim_->clear_collisions();
    }
    if (!root_) return;
    if (!tracked_.empty()) out_->set_tracks(cfg_.output.track);
    if (cfg_.wind.enabled) analyzers_.push_back(std::make_unique<WindRecorder>(cfg_, *sim_->wind(), *out_));
    if (cfg_.wind.enabled && cfg_.wind.bed_following) analyzers_.push_back(std::make_unique<BedRecorder>(cfg_, *out_));
    if (transport) {
      const auto steps = static_cast<std::uint64_t>(std::llround(cfg_.time.duration / sim_->params().dt));
      analyzers_.push_back(
          std::make_unique<TransportRecorder>(cfg_, view(), *out_, bed_.surface, steps / cfg_.diagnostics.every));
    }
  }

  // The end-of-run analyses: the final state as a bed file (a later run can start from it, in
  // transport: `ripples threshold --spin-up`), then each analyzer's summaries (the bed's fits, the
  // transport summary DIR/summary.toml, which marks a finished run for `ripples sweep`).
  void finish_analyzers(Clock::time_point t0, const ContactSprings& springs) {
    save_bed((fs::path(dir_) / "final_bed.h5").string(), view_grains(),
             {cfg_.domain.lx, cfg_.domain.height, floor_name(cfg_.domain.floor)}, springs);
    const RunEnd end{dir_, std::chrono::duration<double>(Clock::now() - t0).count()};
    for (const auto& a : analyzers_) a->end_of_run(end);
  }

  // Every part with state beyond the simulation and the run file, in /parts/<name>. A new
  // recorder with save_state(StateOut&) const and load_state(const StateIn&) adds one line here.
  std::vector<StatePart> state_parts() {
    std::vector<StatePart> p;
    p.push_back(state_part("driver", *this));
    for (const auto& a : analyzers_) {
      Analyzer* an = a.get();
      p.push_back({an->name(), [an](StateOut& s) { an->save(s); },
                   [an, this](const StateIn& s) { an->load(s, legacy_profiles_next_); }});
    }
    return p;
  }

 public:  // for state_part
  // The triggers of the analyzers and of the checkpoints; the bed measure the analyzers use.
  void save_state(StateOut& s) const {
    s.put("series_next", series_.next);
    s.put("snapshots_next", snaps_.next);
    s.put("tracks_next", tracks_.next);
    s.put("checkpoints_next", checkpoints_trigger_.next);
    s.put("last_snapshot_step", last_snapshot_step_);
    s.put("phi_b", bed_.phi_b);
    s.put("bed_surface", bed_.surface);
  }
  void load_state(const StateIn& s) {
    series_.next = s.get_real("series_next");
    snaps_.next = s.get_real("snapshots_next");
    tracks_.next = s.get_real("tracks_next");
    // (Checkpoints written before the analyzers kept their own triggers: the profiles' one.)
    if (s.has("profiles_next")) legacy_profiles_next_ = s.get_real("profiles_next");
    checkpoints_trigger_.next = s.get_real("checkpoints_next");
    last_snapshot_step_ = s.get_uint("last_snapshot_step");
  }

 private:
  void step() {
    try {
      sim_->step();
    } catch (const NumericalFault&) {
      throw;
    } catch (const std::runtime_error& e) {
      // A failure inside the step (the wind's solve on non-finite drag, say): a fault in the
      // grains explains it better.
      if (auto f = checker_->find(*sim_)) checker_->fail(*sim_, *f, fmt::format(" It made the step fail: {}.", e.what()));
      throw;
    }
  }

  // One rank: the simulation's own grains and collision log.
  RunView local_view() {
    return {sim_->grains(), sim_->time(), sim_->step_count(), sim_->wind(), sim_->collisions(),
            [this] { sim_->clear_collisions(); }};
  }
  // What the analyzers see (several ranks: what gather() brought to rank 0).
  RunView view() {
    if (!domain_) return local_view();
    return {*gathered_, sim_->time(), sim_->step_count(), sim_->wind(), gathered_collisions_,
            [this] { gathered_collisions_[0].clear(); }};
  }
  const Grains& view_grains() const { return domain_ ? *gathered_ : sim_->grains(); }

  // Several ranks, a collective: every grain on rank 0 (in id order) and, with collisions, the
  // collision logs of every rank, which are then cleared: they are gathered only at the steps at
  // which the diagnostics take them (so that a checkpoint never falls between the two).
  void gather(bool collisions = false) {
    if (!domain_) return;
    const auto t0 = Clock::now();
    gathered_ = sim_->gathered_grains();
    gather_seconds_ += std::chrono::duration<double>(Clock::now() - t0).count();
    if (root_ && gathered_->size() != grain_count_)
      throw NumericalFault(fmt::format("numerical fault at t = {:.6g} sqrt(d/g), step {}: the ranks hold {} grains, the "
                                       "run has {}. Likely cause: a bug; please report it with the configuration",
                                       sim_->time(), sim_->step_count(), gathered_->size(), grain_count_));
    if (!collisions) return;
    const std::vector<real> logged = sim_->gathered_collisions();
    sim_->clear_collisions();
    gathered_collisions_[0].insert(gathered_collisions_[0].end(), logged.begin(), logged.end());
  }

  // Several ranks: what rank 0 needs gathered after this step (the others follow its word).
  enum Need : unsigned { kView = 1, kSeries = 2, kCollisions = 4, kProgress = 8, kCheckpoint = 16 };
  unsigned needs() const {
    const real t = sim_->time();
    const std::uint64_t step = sim_->step_count();
    unsigned need = 0;
    if (series_.pending(t)) need |= kSeries | kView;
    if (snaps_.pending(t) || (!tracked_.empty() && tracks_.pending(t))) need |= kView;
    for (const auto& a : analyzers_)
      if (a->due(step, t)) need |= kView | (a->uses_collisions() ? kCollisions : 0u);
    if (meter_->due()) need |= kProgress | kView;
    if (checkpoints_trigger_.pending(t) || wall_checkpoint_due()) need |= kCheckpoint;
    return need;
  }

  // Several ranks, after each step: rank 0 says what it needs and every rank whether it was
  // signalled (one collective a step when nothing is due); every rank takes part in the gathers
  // and the checkpoint, rank 0 records. Returns whether a rank was signalled.
  bool ranks_after_step() {
    real word[2] = {static_cast<real>(root_ ? needs() : 0u), static_cast<real>(StopSignals::received() != 0)};
    domain_->sum(word);  // (small integers: exact)
    const auto need = static_cast<unsigned>(word[0]);
    recorded_outputs(need);
    if (need & kCheckpoint) {
      checkpoints_trigger_.due(sim_->time());  // (rank 0's trigger; the others' are not used)
      checkpoint();
    }
    return word[1] > 0;
  }
  void recorded_outputs(unsigned need) {
    if (need & kView) gather((need & kCollisions) != 0);
    SeriesInputs series;
    if (need & kSeries) series = {sim_->energy(), sim_->gathered_contacts()};
    if (!root_) return;
    analyze(view(), &series);
    if (need & kProgress)
      meter_->update(sim_->time(), cfg_.time.duration, sim_->step_count(), grain_count_, false, wind_note());
  }

  // A fault on this rank: the message, and every rank stopped (the CLI's exit code of a fault).
  [[noreturn]] void stop_all_ranks(const std::string& message) const {
    fmt::print(stderr, "ripples: error (rank {} of {}): {}\n", domain_->rank(), domain_->ranks(), message);
    std::fflush(stderr);
    abort_all(3);
  }

  // Several ranks, a collective: the end-of-run line of the grains a rank owns and of the time
  // the ranks spent communicating (rank 0's; empty on the others).
  std::string balance_line() const {
    const std::vector<std::uint64_t> owned = domain_->gather_to_root(std::vector<std::uint64_t>{sim_->grains().owned()});
    const double wall = std::chrono::duration<double>(Clock::now() - t0_).count();
    const std::vector<real> shares =
        domain_->gather_to_root(std::vector<real>{domain_->communication_seconds() / wall, gather_seconds_ / wall});
    if (!root_) return "";
    const auto [lo, hi] = std::minmax_element(owned.begin(), owned.end());
    real comm_lo = 1, comm_hi = 0;
    for (std::size_t r = 0; r < owned.size(); ++r) {
      comm_lo = std::min(comm_lo, shares[2 * r]);
      comm_hi = std::max(comm_hi, shares[2 * r]);
    }
    const double mean = static_cast<double>(grain_count_) / static_cast<double>(owned.size());
    return fmt::format("[ranks] {} ranks: {}-{} grains a rank at the end ({:.1f} % above the mean at most); the exchanges "
                       "and collectives {:.1f}-{:.1f} % of each rank's wall time, the gathers for rank 0's recorders "
                       "{:.1f} % of rank 0's", owned.size(), *lo, *hi, 100 * (static_cast<double>(*hi) / mean - 1),
                       100 * comm_lo, 100 * comm_hi, 100 * shares[1]);
  }

  // The energies and contacts of a time-series row, when several ranks gathered them before.
  struct SeriesInputs {
    Energy energy;
    ContactStats contacts;
  };
  void analyze(const RunView& v, const SeriesInputs* series = nullptr) {
    const real t = v.time;
    if (series_.due(t)) {
      const Energy e = series ? series->energy : sim_->energy();
      const ContactStats& c = series ? series->contacts : sim_->last_contacts();
      std::vector<real> row = {t, static_cast<real>(v.step), e.kinetic, e.potential, e.elastic,
                               static_cast<real>(c.contacts), c.max_overlap};
      if (const Wind* w = v.wind) {
        row.push_back(sediment_flux(v.grains, cfg_.domain.lx, w->phi_b()));
        row.push_back(w->current_u_star());
      }
      out_->append_row(row);
    }
    if (snaps_.due(t)) {
      out_->write_snapshot(v.step, t, v.grains);
      out_->flush();
      last_snapshot_step_ = v.step;
    }
    if (!tracked_.empty() && tracks_.due(t)) out_->append_track_sample(t, v.grains, tracked_);
    for (const auto& a : analyzers_) a->after_step(v);
  }

  bool wall_checkpoint_due() const {
    if (cfg_.output.checkpoint_wall_interval <= 0) return false;
    return std::chrono::duration<double>(Clock::now() - last_wall_checkpoint_).count() >=
           cfg_.output.checkpoint_wall_interval;
  }
  bool checkpoint_due() { return checkpoints_trigger_.due(sim_->time()) || wall_checkpoint_due(); }

  // run.h5 on disk first (so that it holds at least the rows the checkpoint counts), then the
  // checkpoint through a temporary file and a rename. Never with a fault in the state.
  // Several ranks: a collective; rank 0 writes the file, the others take part in the simulation's
  // gathers (Simulation::save_state).
  void checkpoint() {
    const auto w0 = Clock::now();
    checker_->scan(*sim_);
    const std::string path = (fs::path(dir_) / kCheckpointName).string();
    std::optional<CheckpointWriter> writer;
    if (root_) {
      out_->sync();
      writer.emplace(path);
    }
    StateOut root = root_ ? writer->root() : StateOut::discard();
    root.put("time", sim_->time());
    root.put("step", sim_->step_count());
    root.put("threads", static_cast<std::uint64_t>(thread_count()));
    root.put("config", toml_);
    StateOut simulation = root.group("simulation");
    sim_->save_state(simulation);
    if (root_) {
      StateOut run_output = root.group("run_output");
      out_->save_state(run_output);
      StateOut parts = root.group("parts");
      for (const StatePart& p : state_parts()) {
        StateOut g = parts.group(p.name);
        p.save(g);
      }
      writer->commit();
    }
    last_checkpoint_step_ = sim_->step_count();
    last_checkpoint_time_ = sim_->time();
    last_wall_checkpoint_ = Clock::now();
    ++checkpoints_;
    res_.checkpoints = checkpoints_;
    res_.checkpoint_seconds += std::chrono::duration<double>(last_wall_checkpoint_ - w0).count();
  }

  const Config& cfg_;
  std::string dir_, toml_;
  // Several ranks (null on one): the engine's domain. Rank 0 (root_) holds the outputs and the
  // analyzers; gathered_ is the run's every grain there, gathered_collisions_ the diagnostics' log.
  std::shared_ptr<Domain> domain_;
  bool root_ = true;
  std::optional<Grains> gathered_;
  std::vector<std::vector<real>> gathered_collisions_{1};
  std::size_t grain_count_ = 0;  // of the whole run
  double gather_seconds_ = 0;    // in gather()
  std::optional<ProgressMeter> meter_;
  Clock::time_point t0_;
  RunResult res_;
  BedMeasure bed_{1, 0};
  std::unique_ptr<Simulation> sim_;
  std::unique_ptr<RunOutput> out_;
  std::vector<std::size_t> tracked_;
  std::vector<std::unique_ptr<Analyzer>> analyzers_;
  real legacy_profiles_next_ = 0;
  std::optional<FaultChecker> checker_;
  TimeTrigger series_{cfg_.output.timeseries_interval}, snaps_{cfg_.output.snapshot_interval},
      tracks_{cfg_.output.track_interval}, checkpoints_trigger_{cfg_.output.checkpoint_interval};
  std::uint64_t last_snapshot_step_ = UINT64_MAX;
  std::uint64_t last_checkpoint_step_ = UINT64_MAX;
  real last_checkpoint_time_ = 0;
  std::size_t checkpoints_ = 0;
  Clock::time_point last_wall_checkpoint_;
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

struct RunSession::Impl {
  Impl(const Config& c, const std::string& dir, std::string toml, const RunHooks& h)
      : cfg(c), hooks(h), driver(cfg, dir, std::move(toml), h.several_ranks) {}
  const Config cfg;  // (the driver keeps a reference to it)
  const RunHooks hooks;
  Driver driver;
  bool finished = false;
};

RunSession::RunSession(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
RunSession::~RunSession() = default;

namespace {
// A caller that runs on one rank (the Python interface) in a process started on several (by
// mpi4py, say) would run the whole case on each: refused.
void check_ranks(const RunHooks& hooks) {
  if (!hooks.several_ranks && world_size() > 1)
    throw std::runtime_error(fmt::format("this process is one of {} MPI ranks, and a run started here runs on one rank "
                                         "only: run `mpirun -np N ripples run CASE` for a run across ranks",
                                         world_size()));
}
}  // namespace

// Several ranks: every rank builds the same bed (a poured bed settles on each); rank 0 writes the
// files, and a failure there stops every rank (the CLI's abort_all).
std::unique_ptr<RunSession> RunSession::start(const Config& cfg, const RunHooks& hooks) {
  check_ranks(hooks);
  const std::string dir = cfg.output.dir;
  const bool root = world_rank() == 0;
  const std::string toml = to_toml(cfg);
  if (root) {
    ensure_writable_dir(dir);
    // A checkpoint of an earlier run in this folder must never be resumed with this run's files.
    std::error_code ec;
    fs::remove(fs::path(dir) / kCheckpointName, ec);
    if (ec) throw IoError(fmt::format("cannot remove the old checkpoint {}/{}: {}", dir, kCheckpointName, ec.message()));
    write_text_file(fs::path(dir) / "config.toml", toml);
  }
  RunHooks settle_hooks = hooks;
  settle_hooks.progress_lines = hooks.progress_lines && root;
  Bed bed = build_initial(cfg, settle_hooks);
  choose_time_step(cfg, bed.grains);  // a given time.dt checked against these grains' contact time
  auto impl = std::make_unique<Impl>(cfg, dir, toml, hooks);
  if (root)
    save_bed((fs::path(dir) / "bed.h5").string(), bed.grains,
             {cfg.domain.lx, cfg.domain.height, floor_name(cfg.domain.floor)}, bed.springs);
  impl->driver.start(std::move(bed));
  impl->driver.begin(hooks, false);
  return std::unique_ptr<RunSession>(new RunSession(std::move(impl)));
}

namespace {
// What a resume reads and checks before it builds anything: DIR/config.toml (with the new
// duration), the checkpoint (sealed, of a known format) and its configuration, which must be the
// same but for time.duration, not after the checkpoint. Shared by RunSession::resume and
// check_resume, so that a study resumes exactly the points `ripples resume` would.
struct ResumeInputs {
  Config cfg;
  std::unique_ptr<CheckpointReader> reader;
  real time = 0;
  std::uint64_t step = 0;
};

ResumeInputs read_resume(const std::string& dir, std::optional<real> duration) {
  const fs::path folder(dir);
  const std::string ckpt_path = (folder / kCheckpointName).string();
  std::error_code ec;
  if (!fs::exists(ckpt_path, ec))
    throw IoError(fmt::format("'{}': no checkpoint: the run in {} was stopped before its first checkpoint, or "
                              "{} is not a run folder; start it again with `ripples run`", ckpt_path, dir, dir));
  ResumeInputs in;
  in.cfg = load_config_file((folder / "config.toml").string());
  Config& cfg = in.cfg;
  in.reader = std::make_unique<CheckpointReader>(ckpt_path);
  const StateIn root = in.reader->root();
  const std::string saved_toml = root.get_string("config");
  const real t_ckpt = in.time = root.get_real("time");
  Config saved = parse_config(saved_toml, ckpt_path + ": /config", folder.string());
  // Keys added after the run started are absent from its configuration: it goes on as it began
  // (their defaults are those of the older behaviour, except these).
  auto started_before_key = [](const std::string& text, std::string_view key) { return text.find(key) == std::string::npos; };
  if (started_before_key(saved_toml, "volume_every")) saved.diagnostics.volume_every = 1;
  if (started_before_key(read_text_file(folder / "config.toml", ""), "volume_every"))
    cfg.diagnostics.volume_every = 1;
  if (duration) cfg.time.duration = *duration;
  validate(cfg);
  // The last step of a run lands within dt / 2 of time.duration, before or after it (dt from the
  // checkpoint's own count): a finished run resumed with its own duration runs no step.
  const std::uint64_t step_ckpt = in.step = root.get_uint("step");
  const real half_dt = step_ckpt > 0 ? real(0.5) * t_ckpt / static_cast<real>(step_ckpt) : real(0);
  if (cfg.time.duration + half_dt + 1e-9 < t_ckpt)
    throw ConfigError(fmt::format("time.duration = {} is before the checkpoint at t = {:.6g}: the run is already past "
                                  "it; give --duration at least {:.6g}", cfg.time.duration, t_ckpt, t_ckpt));
  {
    Config a = cfg, b = saved;
    a.time.duration = b.time.duration = 0;
    const std::string ta = to_toml(a), tb = to_toml(b);
    if (ta != tb)
      throw ConfigError(fmt::format("{}/config.toml differs from the configuration the checkpoint was written with "
                                    "({}): a resumed run continues the same run; only time.duration may change "
                                    "(ripples resume --duration)", dir, first_difference(ta, tb)));
  }
  return in;
}
}  // namespace

ResumeCheck check_resume(const Config& cfg) {
  const std::string& dir = cfg.output.dir;
  ResumeCheck c;
  std::error_code ec;
  c.found = fs::exists(fs::path(dir) / kCheckpointName, ec);
  if (!c.found) return c;
  try {
    const ResumeInputs in = read_resume(dir, std::nullopt);
    // output.dir names the folder, the same however it is spelt; anything else is another case.
    Config a = in.cfg, b = cfg;
    a.output.dir = b.output.dir = "";
    const std::string ta = to_toml(b), tb = to_toml(a);
    if (ta != tb) {
      c.why = fmt::format("it is of another case: {}", first_difference(ta, tb));
      return c;
    }
    h5::File::open_read((fs::path(dir) / "run.h5").string()).close();  // a missing or non-HDF5 run.h5: start over
    c.usable = true;
    c.time = in.time;
    c.step = in.step;
  } catch (const std::exception& e) {
    c.why = e.what();
  }
  return c;
}

std::unique_ptr<RunSession> RunSession::resume(const std::string& dir, std::optional<real> duration,
                                               const RunHooks& hooks) {
  check_ranks(hooks);
  const fs::path folder(dir);
  const ResumeInputs in = read_resume(dir, duration);
  const Config& cfg = in.cfg;
  const CheckpointReader& reader = *in.reader;
  const StateIn root = reader.root();
  const std::uint64_t threads = root.get_uint("threads");
  const bool first_rank = world_rank() == 0;
  if (first_rank && reader.written_by() != fmt::format("{} ({})", version, git_hash))
    fmt::print(stderr, "[resume] warning: the checkpoint was written by ripples {}, this is ripples {} ({}): the "
               "continuation may differ from an uninterrupted run in the last bits\n", reader.written_by(), version,
               git_hash);
  if (first_rank && static_cast<int>(threads) != thread_count() && root.group("simulation").get_uint("grain_count") >=
      static_cast<std::uint64_t>(kParallelMinGrains))
    fmt::print(stderr, "[resume] warning: the checkpoint was written with {} threads, this process has {}: the "
               "continuation is valid but not bit for bit the uninterrupted run\n", threads, thread_count());
  const std::string toml = to_toml(cfg);  // output.dir as the run wrote it: run.h5 keeps its /config
  if (duration && first_rank) write_text_file(folder / "config.toml", toml);
  auto impl = std::make_unique<Impl>(cfg, dir, toml, hooks);
  impl->driver.resume(root);
  impl->driver.begin(hooks, true);
  return std::unique_ptr<RunSession>(new RunSession(std::move(impl)));
}

int RunSession::advance(std::uint64_t step) {
  if (impl_->finished) throw std::logic_error("RunSession::advance: the run is finished");
  return impl_->driver.advance(step, impl_->hooks);
}

RunResult RunSession::finish() {
  if (impl_->finished) throw std::logic_error("RunSession::finish: the run is finished");
  impl_->finished = true;
  return impl_->driver.finish();
}

bool RunSession::finished() const { return impl_->finished; }
std::uint64_t RunSession::last_step() const { return impl_->driver.steps_total(); }
const Simulation& RunSession::simulation() const { return impl_->driver.simulation(); }
const Config& RunSession::config() const { return impl_->cfg; }
real RunSession::phi_b() const { return impl_->driver.bed_phi_b(); }

RunResult run_case(const Config& cfg, const RunHooks& hooks) {
  const auto run = RunSession::start(cfg, hooks);
  run->advance(run->last_step());
  return run->finish();
}

RunResult resume_case(const std::string& dir, std::optional<real> duration, const RunHooks& hooks) {
  const auto run = RunSession::resume(dir, duration, hooks);
  run->advance(run->last_step());
  return run->finish();
}


}  // namespace ripples
