#include "ripples/engine/simulation.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <unordered_map>

#include <fmt/format.h>

#include "ripples/core/box.hpp"
#include "ripples/dem/integrator.hpp"
#include "ripples/physics/pair_interaction.hpp"
#include "ripples/io/checkpoint.hpp"

namespace ripples {

Simulation::Simulation(Grains grains, const SimParams& params, const ContactSprings& springs,
                       std::shared_ptr<Domain> domain)
    : g_(std::move(grains)), p_(params), domain_(std::move(domain)) {
  // Every grain that is not fixed moves: grains taken from another simulation's quiescent bed
  // (held: zero inverse mass) get their mass back, as Grains::add computes it.
  for (std::size_t i = 0; i < g_.size(); ++i) {
    if (!g_.fixed[i] && g_.inv_mass[i] == 0) g_.set_free_masses(i);
  }
  real rmax = 0.5;
  for (real r : g_.radius) rmax = std::max(rmax, r);
  nl_.configure(p_.box.lx, p_.skin, rmax, p_.skin_max, p_.skin_time);
  wall_history_.assign(g_.size(), 0);
  if (domain_) {
    if (p_.quiescent.enabled)
      throw std::invalid_argument("the quiescent bed (quiescent.enabled) runs on one rank only");
    domain_->configure(p_.box.lx, 2 * rmax + std::max(p_.skin, p_.skin_max));
  }
  if (p_.quiescent.enabled) quiet_ = std::make_unique<QuiescentBed>(p_.quiescent, g_.size());
  rebuild_neighbors();
  import_springs(springs);
  compute_forces(0);
}

void Simulation::rebuild_neighbors(bool sort) {
  if (domain_) {
    rebuild_distributed(sort);
    return;
  }
  if (sort || sort_due()) reorder_grains();
  nl_.build(g_, history_);
}

// With a domain: the owned grains that left go to their new owners (those that came are
// appended), the owned grains are re-sorted if due, the ghosts made anew, and the contact history
// renamed to the new indices before the build carries it over.
void Simulation::rebuild_distributed(bool sort) {
  // The springs of the pairs of the grains that leave go with them (most rebuilds move none).
  ContactSprings leaving, arrived;
  domain_->rebalance(g_);  // (before the grains that leave are known: a moved face sends some)
  std::vector<std::uint8_t> leaves(g_.size(), 0);  // the ghosts stay 0: their owners send them
  bool any_leaves = false;
  for (std::size_t i = 0; i < g_.owned(); ++i) any_leaves |= (leaves[i] = domain_->leaves(g_.x[i])) != 0;
  if (any_leaves && !nl_.start().empty()) {
    const auto& start = nl_.start();
    const auto& partner = nl_.partner();
    for (std::size_t i = 0; i < g_.size(); ++i) {
      for (std::uint32_t k = start[i]; k < start[i + 1]; ++k) {
        const std::uint32_t j = partner[k];
        if (history_[k] == 0 || !(leaves[i] || leaves[j])) continue;
        leaving.id_a.push_back(g_.id[i]);
        leaving.id_b.push_back(g_.id[j]);
        leaving.spring.push_back(history_[k]);
      }
    }
  }
  domain_->migrate(g_, wall_history_, new_index_, leaving, arrived);
  if (sort || sort_due()) {
    const std::size_t n = g_.size();
    nl_.spatial_order(g_, order_);
    g_.reorder(order_, scratch_);
    permute(wall_history_, order_, scratch_.r);
    // where each grain of before is now: through the migration, then the sort
    std::vector<std::uint32_t> sorted_at(n);
    for (std::size_t k = 0; k < n; ++k) sorted_at[order_[k]] = static_cast<std::uint32_t>(k);
    for (auto& i : new_index_)
      if (i != NeighborList::kDropped) i = sorted_at[i];
    ++sorts_;
    last_sort_step_ = steps_;
  }
  domain_->add_ghosts(g_, wall_history_, new_index_);
  if (!nl_.start().empty()) nl_.renumber(new_index_, history_, g_.size());
  nl_.build(g_, history_);
  if (!arrived.empty()) {
    std::vector<real> no_wall(g_.size(), 0);
    place_springs(nl_, g_.id, arrived, history_, no_wall);
  }
}

void Simulation::on_reorder(std::function<void(std::span<const std::uint32_t>)> f) {
  if (domain_)
    throw std::logic_error("Simulation::on_reorder: with a domain the grains' indices change at every rebuild");
  reorder_listeners_.push_back(std::move(f));
}

void Simulation::reorder_grains() {
  const std::size_t n = g_.size();
  nl_.spatial_order(g_, order_);
  new_index_.resize(n);
  for (std::size_t k = 0; k < n; ++k) new_index_[order_[k]] = static_cast<std::uint32_t>(k);
  nl_.renumber(new_index_, history_);
  g_.reorder(order_, scratch_);
  permute(wall_history_, order_, scratch_.r);
  if (quiet_) quiet_->reorder(order_);
  ++sorts_;
  last_sort_step_ = steps_;
  for (const auto& f : reorder_listeners_) f(order_);
}

namespace {
// The grain arrays of the state, by name (one list saves and loads them).
template <class G, class F>
void grain_arrays(G& g, F&& f) {
  f("x", g.x);
  f("z", g.z);
  f("vx", g.vx);
  f("vz", g.vz);
  f("omega", g.omega);
  f("fx", g.fx);
  f("fz", g.fz);
  f("torque", g.torque);
  f("radius", g.radius);
  f("inv_mass", g.inv_mass);
  f("inv_inertia", g.inv_inertia);
  f("fixed", g.fixed);
  f("id", g.id);
}
}  // namespace

void Simulation::save_state(StateOut& s) const {
  if (domain_) {
    save_distributed(s);
    return;
  }
  s.put("time", time_);
  s.put("step", steps_);
  s.put("dt", p_.dt);
  s.put("grain_count", static_cast<std::uint64_t>(g_.size()));
  s.put("contacts", static_cast<std::uint64_t>(stats_.contacts));
  s.put("max_overlap", stats_.max_overlap);
  s.put("collision_speed", workspace_.collision_speed);
  s.put("sorts", sorts_);
  s.put("last_sort_step", last_sort_step_);
  StateOut grains = s.group("grains");
  grain_arrays(g_, [&](const char* name, const auto& v) {
    using T = typename std::decay_t<decltype(v)>::value_type;
    grains.put(name, std::span<const T>(v));
  });
  StateOut contacts = s.group("contacts");
  contacts.put("reference_x", std::span<const real>(nl_.reference_x()));
  contacts.put("reference_z", std::span<const real>(nl_.reference_z()));
  contacts.put("reference_skin", std::span<const real>(nl_.reference_skin()));
  contacts.put("history", std::span<const real>(history_));
  contacts.put("wall_history", std::span<const real>(wall_history_));
  contacts.put("collisions", workspace_.collisions);
  if (wind_) {
    StateOut w = s.group("wind");
    wind_->save_state(w);
  }
  if (quiet_) {
    StateOut q = s.group("quiescent");
    quiet_->save_state(q);
  }
}

Simulation::Simulation(const StateIn& s, const SimParams& params, const WindSettings* wind,
                       std::shared_ptr<Domain> domain)
    : p_(params), domain_(std::move(domain)) {
  if (domain_) {
    restore_distributed(s, wind);
    return;
  }
  const real dt = s.get_real("dt");
  if (dt != p_.dt)
    s.fail(fmt::format("the checkpoint was written with dt = {:.17g}, the configuration gives dt = {:.17g}", dt,
                       p_.dt));
  const std::size_t n = static_cast<std::size_t>(s.get_uint("grain_count"));
  const StateIn grains = s.group("grains");
  grain_arrays(g_, [&](const char* name, auto& v) { grains.get(name, v, n); });
  for (std::size_t i = 0; i < n; ++i)
    if (!(g_.radius[i] > 0)) grains.fail(fmt::format("radius[{}] = {} is not a radius", i, g_.radius[i]));
  time_ = s.get_real("time");
  steps_ = s.get_uint("step");
  stats_.contacts = static_cast<std::size_t>(s.get_uint("contacts"));
  stats_.max_overlap = s.get_real("max_overlap");
  workspace_.collision_speed = s.get_real("collision_speed");
  sorts_ = s.get_uint("sorts");
  last_sort_step_ = s.get_uint("last_sort_step");

  // The quiescent bed: held grains have zero inverse mass (saved with the grains).
  if (p_.quiescent.enabled) {
    quiet_ = std::make_unique<QuiescentBed>(p_.quiescent, n);
    if (s.has("quiescent")) quiet_->load_state(s.group("quiescent"), n);  // else: started now, nothing held
    for (std::size_t i = 0; i < n; ++i)
      if (quiet_->held(i) && (g_.inv_mass[i] != 0 || g_.fixed[i]))
        s.fail(fmt::format("grain {} is held but not immobile (inv_mass {}, fixed {})", i, g_.inv_mass[i],
                           g_.fixed[i]));
  } else if (s.has("quiescent")) {
    s.fail("the checkpoint has a quiescent bed (held grains) but the run has quiescent.enabled = false");
  }

  // The neighbour list as it was: built from the positions of its last build, it is the same
  // list (the build is a function of the positions, radii and immobile grains: held grains are
  // held and woken only with a rebuild), and it will be rebuilt at the same step as the saved one
  // would have been.
  const StateIn contacts = s.group("contacts");
  real rmax = 0.5;
  for (real r : g_.radius) rmax = std::max(rmax, r);
  nl_.configure(p_.box.lx, p_.skin, rmax, p_.skin_max, p_.skin_time);
  {
    Grains at_build = g_;
    contacts.get("reference_x", at_build.x, n);
    contacts.get("reference_z", at_build.z, n);
    // The skins of that build (checkpoints from before per-grain skins: the one skin).
    std::vector<real> skins;
    if (contacts.has("reference_skin")) contacts.get("reference_skin", skins, n);
    nl_.build(at_build, history_, skins);
  }
  contacts.get("history", history_, nl_.pair_count());
  contacts.get("wall_history", wall_history_, n);
  if (wind) {
    if (!s.has("wind")) s.fail("the run has wind but the checkpoint has no wind state");
    wind_ = std::make_unique<Wind>(*wind, p_.box.lx, p_.dt, p_.gravity, s.group("wind"));
  } else if (s.has("wind")) {
    s.fail("the checkpoint has a wind state but the run has no wind");
  }
}

void Simulation::restore_collisions(const StateIn& s) {
  if (domain_) return;  // the restoring constructor gave each rank its own log
  workspace_.collisions = s.group("contacts").get_lists("collisions");
}

void Simulation::import_springs(const ContactSprings& springs) {
  if (springs.empty()) return;
  place_springs(nl_, g_.id, springs, history_, wall_history_);
}

// The springs of a list by id: each pair of the list found in springs gets its value, each grain
// its wall spring (the others are left as they are).
void Simulation::place_springs(const NeighborList& nl, std::span<const std::uint64_t> ids, const ContactSprings& springs,
                               std::vector<real>& history, std::vector<real>& wall) {
  std::unordered_map<std::uint64_t, std::uint32_t> index;
  index.reserve(ids.size());
  for (std::size_t i = 0; i < ids.size(); ++i) index[ids[i]] = static_cast<std::uint32_t>(i);
  const auto& start = nl.start();
  const auto& partner = nl.partner();
  for (std::size_t k = 0; k < springs.spring.size(); ++k) {
    const auto a = index.find(springs.id_a[k]), b = index.find(springs.id_b[k]);
    if (a == index.end() || b == index.end()) continue;
    const std::uint32_t i = std::min(a->second, b->second), j = std::max(a->second, b->second);
    const auto first = partner.begin() + start[i], last = partner.begin() + start[i + 1];
    const auto it = std::lower_bound(first, last, j);  // partners are sorted
    if (it != last && *it == j) history[static_cast<std::size_t>(it - partner.begin())] = springs.spring[k];
  }
  for (std::size_t k = 0; k < springs.wall_spring.size(); ++k) {
    const auto a = index.find(springs.wall_id[k]);
    if (a != index.end()) wall[a->second] = springs.wall_spring[k];
  }
}

ContactSprings Simulation::springs() const {
  ContactSprings s;
  const auto& start = nl_.start();
  const auto& partner = nl_.partner();
  for (std::size_t i = 0; i < g_.size(); ++i) {
    for (std::uint32_t k = start[i]; k < start[i + 1]; ++k) {
      if (history_[k] == 0) continue;
      s.id_a.push_back(g_.id[i]);
      s.id_b.push_back(g_.id[partner[k]]);
      s.spring.push_back(history_[k]);
    }
    if (wall_history_[i] != 0) {
      s.wall_id.push_back(g_.id[i]);
      s.wall_spring.push_back(wall_history_[i]);
    }
  }
  if (quiet_) quiet_->append_kept_springs(s);  // those of the held grains, kept by id
  return s;
}

// The loads in the step's order: gravity, the floor, then the pairs (first_half_step does the
// first two in the step itself).
void Simulation::contact_forces(real spring_dt) {
  reset_forces(g_, p_.gravity);
  pair_forces(compute_floor_contacts(g_, wall_history_, p_.contact, spring_dt), spring_dt);
}

void Simulation::pair_forces(const ContactStats& floor, real spring_dt) {
  stats_ = compute_pair_contacts(g_, nl_, history_, p_.contact, p_.box.lx, spring_dt, workspace_);
  stats_.contacts += floor.contacts;
  stats_.max_overlap = std::max(stats_.max_overlap, floor.max_overlap);
}

void Simulation::compute_forces(real spring_dt) {
  contact_forces(spring_dt);
  if (wind_) wind_->apply_forces(g_);
}

void Simulation::enable_wind(const WindSettings& cfg, real phi_b, real bed_surface) {
  Wind::RankSum rank_sum;
  if (domain_) rank_sum = [d = domain_.get()](std::span<real> v) { d->sum(v); };
  wind_ = std::make_unique<Wind>(cfg, p_.box.lx, p_.box.height, phi_b, bed_surface, p_.dt, p_.gravity, g_, time_,
                                 std::move(rank_sum));
  compute_forces(0);
  wind_->discard_samples();  // the forces of the initial state are not a step
}

void Simulation::step() {
  if (!timing_) {
    advance([](double PhaseTimes::*) {});
    return;
  }
  using Clock = std::chrono::steady_clock;
  advance([this, last = Clock::now()](double PhaseTimes::*phase) mutable {
    const auto now = Clock::now();
    phases_.*phase += std::chrono::duration<double>(now - last).count();
    last = now;
  });
}

// One step; lap(phase) after each phase (a no-op unless phases are timed).
template <class Lap>
void Simulation::advance(Lap&& lap) {
  const real half = real(0.5) * p_.dt;
  const FirstHalfParams first{half, p_.dt, p_.box.lx, p_.box.height, p_.gravity, p_.contact};
  FirstHalfResult r =
      first_half_step(g_, first, wall_history_, nl_.reference_x(), nl_.reference_z(), nl_.rebuild_limit2());
  if (domain_) r.moved = domain_->any(r.moved);  // a ghost here may have moved on its owner
  lap(&PhaseTimes::integrate);
  if (quiet_ && !r.moved && quiet_->wake_due(steps_)) {
    r.moved = true;
    quiet_->count_forced_rebuild();
  }
  if (r.moved) {
    rebuild_in_step(r.floor);
  } else if (domain_) {
    domain_->update_ghosts(g_);
  }
  lap(&PhaseTimes::neighbor);
  pair_forces(r.floor, p_.dt);
  lap(&PhaseTimes::contacts);
  if (wind_) wind_->apply_forces(g_);
  lap(&PhaseTimes::fluid_forces);
  kick(g_, half);
  time_ += p_.dt;
  ++steps_;
  lap(&PhaseTimes::integrate);
  if (wind_) wind_->end_step(g_, time_);
  lap(&PhaseTimes::fluid);
  if (quiet_) quiescent_step();
  lap(&PhaseTimes::quiescent);
}

void Simulation::quiescent_step() { quiet_->after_forces(g_, nl_, p_.box.lx, p_.gravity, steps_); }

// The step's rebuild, where the quiescent bed's marked grains are held and woken: the pairs of
// two immobile grains leave the list, their springs kept by id until one of the two wakes.
void Simulation::rebuild_in_step(ContactStats& floor) {
  if (!quiet_ || !quiet_->pending()) {
    rebuild_neighbors();
    return;
  }
  quiet_->apply(g_, p_.gravity);
  quiet_->freeze(g_, nl_, history_, wall_history_);
  rebuild_neighbors();
  quiet_->thaw(g_, nl_, history_, wall_history_);
  // The woken grains' floor contacts, which first_half_step skipped (as its loop does them).
  for (std::size_t i = 0; i < g_.size(); ++i) {
    if (!quiet_->woken(i)) continue;
    const FloorInteraction f =
        floor_interaction(wall_contact(p_.contact, g_.inv_mass[i]), g_.z[i], g_.radius[i], true, g_.vx[i], g_.vz[i],
                          g_.omega[i], wall_history_[i], p_.dt);
    wall_history_[i] = f.spring;
    if (!f.touch) continue;
    g_.fx[i] += f.fx;
    g_.fz[i] += f.fz;
    g_.torque[i] += f.torque;
    ++floor.contacts;
    floor.max_overlap = std::max(floor.max_overlap, f.overlap);
  }
  quiet_->clear_woken();
}

std::size_t Simulation::memory_bytes() const {
  auto bytes = [](const auto& v) { return v.capacity() * sizeof(v[0]); };
  std::size_t b = 0;
  for (const auto* v : {&g_.x, &g_.z, &g_.vx, &g_.vz, &g_.omega, &g_.fx, &g_.fz, &g_.torque, &g_.radius, &g_.inv_mass,
                        &g_.inv_inertia, &history_, &wall_history_, &scratch_.r})
    b += bytes(*v);
  b += bytes(g_.fixed) + bytes(g_.id) + bytes(order_) + bytes(new_index_) + bytes(scratch_.u8) + bytes(scratch_.u64);
  for (const auto& f : workspace_.foreign) b += bytes(f);
  for (const auto& c : workspace_.collisions) b += bytes(c);
  return b + nl_.memory_bytes();
}

real Simulation::kinetic_energy_of(std::size_t i) const {
  if (g_.inv_mass[i] == 0) return 0;  // held (at rest)
  const real m = 1 / g_.inv_mass[i], inertia = 1 / g_.inv_inertia[i];
  return 0.5 * m * (g_.vx[i] * g_.vx[i] + g_.vz[i] * g_.vz[i]) + 0.5 * inertia * g_.omega[i] * g_.omega[i];
}

Energy Simulation::energy() const {
  Energy e;
  const std::size_t owned = g_.owned();
  for (std::size_t i = 0; i < owned; ++i) {
    if (g_.fixed[i]) continue;
    e.kinetic += kinetic_energy_of(i);
    const real m = g_.inv_mass[i] > 0 ? 1 / g_.inv_mass[i] : g_.mass(i);  // (held grains: from the diameter)
    e.potential += m * p_.gravity * g_.z[i];
  }
  const auto& start = nl_.start();
  const auto& partner = nl_.partner();
  for (std::size_t i = 0; i < g_.size(); ++i) {
    for (std::uint32_t k = start[i]; k < start[i + 1]; ++k) {
      const std::uint32_t j = partner[k];
      // With a domain a pair of an owned grain and a ghost is on both ranks: half here.
      const real share = real(0.5) * (real(i < owned) + real(j < owned));
      if (share == 0) continue;
      // The overlap of the step's own kernel (no velocities: the springs are not advanced).
      const PairInteraction f = pair_interaction(p_.contact, min_image(g_.x[i] - g_.x[j], p_.box.lx), g_.z[i] - g_.z[j],
                                                 g_.radius[i], g_.radius[j], 0, 0, 0, 0, history_[k], 0);
      if (f.touch()) e.elastic += share * contact_energy(p_.contact, f.overlap, history_[k]);
    }
    if (i >= owned) continue;
    const FloorInteraction w =
        floor_interaction(p_.contact, g_.z[i], g_.radius[i], !g_.fixed[i], 0, 0, 0, wall_history_[i], 0);
    if (w.touch) e.elastic += contact_energy(p_.contact, w.overlap, wall_history_[i]);
  }
  if (domain_) {
    real parts[3] = {e.kinetic, e.potential, e.elastic};
    domain_->sum(parts);
    e = {parts[0], parts[1], parts[2]};
  }
  return e;
}

real Simulation::kinetic_energy_per_free_grain() const {
  real sums[2] = {0, 0};  // kinetic energy, free grains
  for (std::size_t i = 0; i < g_.owned(); ++i) {
    if (g_.fixed[i]) continue;
    sums[0] += kinetic_energy_of(i);
    sums[1] += 1;
  }
  if (domain_) domain_->sum(sums);
  return sums[1] > 0 ? sums[0] / sums[1] : 0;
}

}  // namespace ripples
