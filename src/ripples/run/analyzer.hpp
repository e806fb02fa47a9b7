// The analyzer interface: every recorder that measures something while a run goes (the wind's
// profiles, the bed's Z(x, t), the transport diagnostics) is an Analyzer, and the driver
// (run/run.cpp) knows them only through it. Adding a diagnostic is writing one Analyzer and adding
// it to the driver's list (Driver::make_analyzers): the driver calls it after every step with a
// RunView of the run, tells it of every re-sort of the grains, saves and restores its state with
// each checkpoint (its own part, /parts/<name>), and lets it write its summaries at the end.
#pragma once

#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "ripples/core/real.hpp"

namespace ripples {

struct Grains;
class Wind;
class StateOut;
class StateIn;

// What an analyzer sees of the run after a step. One rank: the simulation's own grains, in its
// order (reorder() follows its re-sorts). Several ranks: every grain of the run gathered on rank
// 0 in id order, an order that never changes (the analyzers live on rank 0 only). The wind is
// the same on every rank.
struct RunView {
  const Grains& grains;
  real time = 0;
  std::uint64_t step = 0;
  const Wind* wind = nullptr;  // null without the wind
  // The collision log (Simulation::log_collisions) since it was last cleared, as lists of
  // contact-point heights, and what clears it.
  std::span<const std::vector<real>> collisions;
  std::function<void()> clear_collisions;
};

// A schedule in simulated time: due at t = 0, interval, 2 interval, ... (0: never). A late call
// skips the times already past.
struct TimeTrigger {
  real interval = 0, next = 0;
  bool pending(real t) const { return interval > 0 && t + 1e-12 >= next; }  // due(t) would be true
  bool due(real t) {
    if (!pending(t)) return false;
    next += interval;
    while (next <= t) next += interval;
    return true;
  }
};

// What the end of a run tells the analyzers.
struct RunEnd {
  std::string dir;           // the run's output folder
  double wall_seconds = 0;   // the run's wall time so far [s]
};

class Analyzer {
 public:
  // interval > 0: the analyzer records when that time trigger is due (output.profile_interval, say);
  // 0: after every step (it keeps a schedule of its own, in steps).
  explicit Analyzer(real interval = 0) : trigger_{interval} {}
  virtual ~Analyzer() = default;
  Analyzer(const Analyzer&) = delete;
  Analyzer& operator=(const Analyzer&) = delete;

  // The name of its part of the checkpoint.
  virtual const char* name() const = 0;

  // After every step (and once at t = 0 of a new run).
  void after_step(const RunView& run);
  // Whether after_step at (step, t) would record: the driver of several ranks gathers the run's
  // state only then.
  bool due(std::uint64_t step, real t) const;
  // After every re-sort of the grains: grain k is now grain order[k] of before.
  virtual void reorder(std::span<const std::uint32_t> /*order*/) {}
  // Its state, with its trigger: a resumed run records what the uninterrupted one would have.
  // legacy_next: the trigger's next time for a checkpoint that holds none (written before the
  // analyzers kept their triggers: the driver's profiles_next).
  void save(StateOut& s) const;
  void load(const StateIn& s, real legacy_next);
  // At the end of the run (not when a signal stops it): summaries, files, log lines.
  virtual void end_of_run(const RunEnd& end) = 0;

 protected:
  virtual void record(const RunView& run) = 0;
  // For an analyzer that records after every step (interval 0): whether it records at this step.
  virtual bool due_at_step(std::uint64_t /*step*/) const { return true; }
 public:
  // Whether it reads RunView::collisions (several ranks gather them only then).
  virtual bool uses_collisions() const { return false; }
 protected:
  virtual void save_state(StateOut& s) const = 0;
  virtual void load_state(const StateIn& s) = 0;

 private:
  TimeTrigger trigger_;
};

}  // namespace ripples
