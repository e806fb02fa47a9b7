// The quiescent bed: grains deep in a bed at rest are held in place and skipped by the step.
//
// A held grain has zero inverse mass and inertia and zero velocity, so the integrator leaves it
// where it is, gravity and the floor are not applied to it, the wind gives it no force below the
// column, and the neighbour list leaves out the pairs of two immobile grains (held or fixed), as
// it does for the glued floor. Its contacts with awake grains are computed as usual, so they are
// exact for the awake grain; their load on the held grain is its load sensor.
//
// Every check_every steps (check):
//   - the depth of every free grain under the bed: the grain volume above its height in its
//     column of width `column` and the two next to it (the shallowest of the three), divided by
//     the column's width, the box's thickness and kPackedFraction, in d of packed bed;
//   - an awake grain is at rest at this check if it moved less than rest_distance since the last
//     check (a distance, not a speed: the bed's elastic vibrations reach speeds of 0.01-0.1
//     sqrt(g d) at amplitudes of 1e-3 d); after rest_checks consecutive checks at rest, at a
//     depth of hold_depth or more, it is held;
//   - a held grain whose depth is below wake_depth wakes (the surface came down to it).
// Every watch_every steps (after_forces):
//   - a held grain wakes when an awake grain that moved more than wake_distance since the last
//     check touches it (the pairs of a held and an awake grain are listed after each neighbour
//     build);
//   - a held grain wakes when the load of its awake neighbours differs from the reference load F
//     by more than wake_load (|F| + m g) (a strong impulse through the bed's force chains). The
//     reference is the load of the first step after each change of the held set (rebase).
// Marked grains are held or woken at the next neighbour rebuild (which the step does anyway when
// a grain has moved by half its skin), so that the held set changes without rebuilds of its own;
// a wake that has waited wake_delay steps forces one. A woken grain starts at rest, with the
// contact springs it had when it was held (kept by grain id, frozen, while both grains of a pair
// were immobile).
#pragma once

#include <cstdint>
#include <span>
#include <unordered_map>
#include <vector>

#include "ripples/core/contact_springs.hpp"
#include "ripples/core/grains.hpp"
#include "ripples/neighbor/neighbor_list.hpp"

namespace ripples {

class StateOut;
class StateIn;

// The volume fraction that converts a grain volume above a grain into a depth of packed bed.
inline constexpr real kPackedFraction = 0.6;

struct QuiescentParams {
  bool enabled = false;
  real hold_depth = 6;     // [d of packed bed] a grain deeper than this may be held
  real wake_depth = 4;     // [d of packed bed] a held grain shallower than this wakes
  real rest_distance = 0.01;  // [d] at rest: moved less than this between two checks
  std::uint64_t rest_checks = 4;   // consecutive checks at rest before a grain is held
  std::uint64_t check_every = 500;  // [steps] between checks
  std::uint64_t wake_delay = 100;   // [steps] the longest a marked wake waits for a rebuild
  std::uint64_t watch_every = 5;    // [steps] between two looks at the held grains' loads and touches (a contact lasts 20-50)
  real wake_distance = 0.05;  // [d] an awake grain that moved this far since the last check wakes the held grains it touches
  real wake_load = 5;      // the change of load, in (|reference load| + m_i g), that wakes a held grain
  real column = 2;         // [d] the columns' width for the depth
};

// What changed at a step: grains held, grains woken.
struct QuiescentEvents {
  std::size_t held = 0, woken = 0;
  bool any() const { return held + woken > 0; }
};

class QuiescentBed {
 public:
  QuiescentBed(const QuiescentParams& p, std::size_t n) : p_(p) { resize(n); }

  const QuiescentParams& params() const { return p_; }
  // At the end of a step: marks the held grains to wake (touched by a grain that moved, a change
  // of load; every check_every steps, by depth) and the awake grains to hold (every check_every
  // steps). Or, at the first step after the held set changed, takes the loads as the reference.
  void after_forces(const Grains& g, const NeighborList& nl, real lx, real gravity, std::uint64_t step);
  // Marked grains wait for the next neighbour rebuild; a wake marked wake_delay steps ago or more
  // forces one (Simulation::advance).
  bool pending() const { return pending_count_ > 0; }
  bool wake_due(std::uint64_t step) const { return wake_pending_since_ != kNever && step - wake_pending_since_ >= p_.wake_delay; }
  // Right before a rebuild: holds and wakes the marked grains (masses, velocities, the step's
  // loads: a woken grain starts at rest with its weight). Then the caller freezes the springs of
  // the pairs that became immobile, rebuilds, thaws the springs of the woken grains and, after it
  // has added their floor contacts (woken()), calls clear_woken().
  QuiescentEvents apply(Grains& g, real gravity);
  // Before the rebuild: the springs of the pairs in nl whose grains are both immobile now, and the
  // wall springs of the grains held now, kept by grain id.
  void freeze(const Grains& g, const NeighborList& nl, std::span<const real> history, std::span<const real> wall);
  // After the rebuild: the kept springs of the pairs with a grain woken by apply, back into
  // history (aligned with nl) and wall.
  void thaw(const Grains& g, const NeighborList& nl, std::span<real> history, std::span<real> wall);
  bool woken(std::size_t i) const { return woken_[i] != 0; }
  void clear_woken();

  // Appends the kept springs (pairs of two immobile grains, walls of held grains) to s, sorted by
  // grain ids: with the list's, the whole contact history (Simulation::springs).
  void append_kept_springs(ContactSprings& s) const;

  void reorder(std::span<const std::uint32_t> order);
  void save_state(StateOut& s) const;
  void load_state(const StateIn& s, std::size_t n);

  std::size_t held_count() const { return held_count_; }
  std::uint64_t holds() const { return holds_; }  // grains held since the start
  std::uint64_t wakes() const { return wakes_; }  // grains woken since the start
  // Wakes by cause since the start: touched by a moving grain, by a change of load, by depth.
  std::uint64_t wakes_touch() const { return wake_cause_[0]; }
  std::uint64_t wakes_load() const { return wake_cause_[1]; }
  std::uint64_t wakes_depth() const { return wake_cause_[2]; }
  std::uint64_t event_steps() const { return event_steps_; }  // rebuilds that changed the held set
  std::uint64_t forced_rebuilds() const { return forced_; }  // rebuilds forced by a wake's wake_delay
  void count_forced_rebuild() { ++forced_; }
  bool held(std::size_t i) const { return held_[i] != 0; }
  // The depth of each free grain at the last check [d of packed bed] (0 for fixed grains).
  const std::vector<real>& depth() const { return depth_; }

 private:
  void resize(std::size_t n);
  void list_boundary(const Grains& g, const NeighborList& nl);  // the held-awake pairs of nl
  void measure_depth(const Grains& g, real lx);
  static constexpr std::uint8_t kHold = 1, kWake = 2;
  static constexpr std::uint64_t kNever = ~std::uint64_t(0);
  void mark(std::size_t i, std::uint8_t what, int cause, std::uint64_t step);

  struct PairKey {
    std::uint64_t a, b;
    bool operator==(const PairKey&) const = default;
  };
  struct PairHash {
    std::size_t operator()(const PairKey& k) const { return std::hash<std::uint64_t>()(k.a * 0x9E3779B97F4A7C15ull ^ k.b); }
  };
  static PairKey key(std::uint64_t a, std::uint64_t b) { return a < b ? PairKey{a, b} : PairKey{b, a}; }

  QuiescentParams p_;
  std::vector<std::uint8_t> held_, woken_;  // woken_: woken by apply (until clear_woken)
  std::vector<std::uint8_t> pending_;       // kHold, kWake: marked for the next rebuild
  std::size_t pending_count_ = 0;
  std::uint64_t wake_pending_since_ = kNever;  // the step of the oldest marked wake
  std::vector<std::uint64_t> rest_;         // consecutive checks at rest
  std::vector<real> ref_fx_, ref_fz_, depth_;
  std::vector<real> check_x_, check_z_;  // the positions at the last check
  std::unordered_map<PairKey, real, PairHash> frozen_;   // pair springs by grain ids
  std::unordered_map<std::uint64_t, real> frozen_wall_;  // wall springs by grain id
  bool rebase_ = false, first_check_ = true;
  std::size_t held_count_ = 0;
  std::uint64_t holds_ = 0, wakes_ = 0, event_steps_ = 0, forced_ = 0, wake_cause_[3] = {0, 0, 0};
  std::vector<real> column_volume_;  // scratch of measure_depth
  // The pairs of nl with one held and one awake grain: (held, awake), for the list of build `listed_build_`.
  std::vector<std::pair<std::uint32_t, std::uint32_t>> boundary_;
  std::uint64_t listed_build_ = ~std::uint64_t(0);
};

}  // namespace ripples
