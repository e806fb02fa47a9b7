// Checkpoints of a simulation on several ranks (Simulation::save_state, the restoring
// constructor, with a Domain).
//
// The file is the serial one: every grain by id, the positions of the last neighbour rebuild, and
// the contact history aligned with the list a serial run builds from them, so that a serial run,
// or one on any number of ranks, resumes it. Beside it, group "domain" holds each rank's own part
// (rank_<r>/counts and rank_<r>/values, laid out as save_distributed writes them): the order of its
// grains and ghosts, its copy of the contact history (a pair across a slab face is on two ranks,
// each with its own last bits), its collision log, its part of the wind's sums and the domain's
// state. A run resumed on as many ranks takes its part back and goes on bit for bit.
#include <algorithm>
#include <numeric>
#include <stdexcept>
#include <unordered_map>

#include <fmt/format.h>

#include "ripples/engine/simulation.hpp"
#include "ripples/io/checkpoint.hpp"

namespace ripples {

namespace {

// The positions of grains g replaced by those of the last rebuild.
Grains at_positions(Grains g, std::span<const real> x, std::span<const real> z) {
  std::copy(x.begin(), x.end(), g.x.begin());
  std::copy(z.begin(), z.end(), g.z.begin());
  return g;
}

// Index of each id in ids.
std::unordered_map<std::uint64_t, std::uint32_t> index_of(std::span<const std::uint64_t> ids) {
  std::unordered_map<std::uint64_t, std::uint32_t> index;
  index.reserve(ids.size());
  for (std::size_t i = 0; i < ids.size(); ++i) index[ids[i]] = static_cast<std::uint32_t>(i);
  return index;
}

template <class T>
std::vector<T> picked(const std::vector<T>& v, std::span<const std::uint32_t> at) {
  std::vector<T> out(at.size());
  for (std::size_t k = 0; k < at.size(); ++k) out[k] = v[at[k]];
  return out;
}

// Every rank's owned grains on rank 0, in id order (nothing on the other ranks): the order, and
// any per-grain array of the owned grains gathered in it.
class ByIdOnRoot {
 public:
  ByIdOnRoot(const Domain& d, const Grains& g)
      : d_(d), owned_(g.owned()), ids_(d.gather_to_root(std::span(g.id.data(), owned_))), by_id_(ids_.size()) {
    std::iota(by_id_.begin(), by_id_.end(), 0u);
    std::sort(by_id_.begin(), by_id_.end(), [&](std::uint32_t a, std::uint32_t b) { return ids_[a] < ids_[b]; });
  }
  std::vector<real> operator()(const std::vector<real>& v) const {
    return picked(d_.gather_to_root(std::span(v.data(), owned_)), by_id_);
  }
  Grains grains(const Grains& g) const {
    const ByIdOnRoot& gathered = *this;
    Grains all;
    all.x = gathered(g.x), all.z = gathered(g.z), all.vx = gathered(g.vx), all.vz = gathered(g.vz);
    all.omega = gathered(g.omega), all.fx = gathered(g.fx), all.fz = gathered(g.fz), all.torque = gathered(g.torque);
    all.radius = gathered(g.radius), all.inv_mass = gathered(g.inv_mass), all.inv_inertia = gathered(g.inv_inertia);
    const std::vector<std::uint64_t> fixed(g.fixed.begin(), g.fixed.begin() + static_cast<std::ptrdiff_t>(owned_));
    for (const std::uint64_t f : picked(d_.gather_to_root(fixed), by_id_)) all.fixed.push_back(static_cast<std::uint8_t>(f));
    all.id = picked(ids_, by_id_);
    return all;
  }

 private:
  const Domain& d_;
  std::size_t owned_;
  std::vector<std::uint64_t> ids_;
  std::vector<std::uint32_t> by_id_;
};

}  // namespace

// The springs, each pair once: from the rank that owns its grain of lower id; on rank 0.
ContactSprings Simulation::gathered_pair_springs() const {
  const Domain& d = *domain_;
  const std::size_t owned = g_.owned();
  std::vector<std::uint64_t> pair_ids;
  std::vector<real> pair_springs;
  const auto& start = nl_.start();
  const auto& partner = nl_.partner();
  for (std::size_t i = 0; i < g_.size(); ++i)
    for (std::uint32_t k = start[i]; k < start[i + 1]; ++k) {
      const std::uint32_t j = partner[k];
      const std::size_t lower = g_.id[i] < g_.id[j] ? i : j;
      if (history_[k] == 0 || lower >= owned) continue;
      pair_ids.push_back(g_.id[i]);
      pair_ids.push_back(g_.id[j]);
      pair_springs.push_back(history_[k]);
    }
  const std::vector<std::uint64_t> all_pair_ids = d.gather_to_root(pair_ids);
  const std::vector<real> all_springs = d.gather_to_root(pair_springs);
  ContactSprings springs;
  for (std::size_t k = 0; k < all_springs.size(); ++k) {
    springs.id_a.push_back(all_pair_ids[2 * k]);
    springs.id_b.push_back(all_pair_ids[2 * k + 1]);
    springs.spring.push_back(all_springs[k]);
  }
  return springs;
}

Grains Simulation::gathered_grains() const {
  if (!domain_) return g_;
  return domain_->gather_grains_to_root(g_);
}

ContactSprings Simulation::gathered_springs() const {
  if (!domain_) return springs();
  ContactSprings s = gathered_pair_springs();
  const std::size_t owned = g_.owned();
  std::vector<std::uint64_t> ids;
  std::vector<real> wall;
  for (std::size_t i = 0; i < owned; ++i)
    if (wall_history_[i] != 0) {
      ids.push_back(g_.id[i]);
      wall.push_back(wall_history_[i]);
    }
  s.wall_id = domain_->gather_to_root(ids);
  s.wall_spring = domain_->gather_to_root(wall);
  return s;
}

std::vector<real> Simulation::gathered_collisions() const {
  std::vector<real> mine;
  for (const auto& list : workspace_.collisions) mine.insert(mine.end(), list.begin(), list.end());
  return domain_ ? domain_->gather_to_root(mine) : mine;
}

ContactStats Simulation::gathered_contacts() const {
  if (!domain_) return stats_;
  const std::vector<std::uint64_t> contacts = domain_->gather_to_root(std::vector<std::uint64_t>{stats_.contacts});
  const std::vector<real> overlap = domain_->gather_to_root(std::vector<real>{stats_.max_overlap});
  ContactStats all;
  for (const std::uint64_t c : contacts) all.contacts += static_cast<std::size_t>(c);
  for (const real o : overlap) all.max_overlap = std::max(all.max_overlap, o);
  return all;
}

void Simulation::save_distributed(StateOut& s) const {
  const Domain& d = *domain_;
  const ByIdOnRoot gathered(d, g_);
  const Grains all = gathered.grains(g_);
  const std::vector<real> ref_x = gathered(nl_.reference_x()), ref_z = gathered(nl_.reference_z());
  const std::vector<real> ref_skin = gathered(nl_.reference_skin()), wall = gathered(wall_history_);
  const ContactSprings pair_springs = gathered_pair_springs();

  // This rank's own part, on rank 0 (see the file comment): counts = [grains, ghosts, contacts,
  // history length, collision lists, each list's length, ids..., domain...]; values =
  // [max_overlap, history..., collisions..., wind part..., domain...].
  std::vector<std::uint64_t> counts = {g_.size(), g_.ghosts, stats_.contacts, history_.size(),
                                       workspace_.collisions.size()};
  std::vector<real> values = {stats_.max_overlap};
  for (const auto& list : workspace_.collisions) counts.push_back(list.size());
  counts.insert(counts.end(), g_.id.begin(), g_.id.end());
  values.insert(values.end(), history_.begin(), history_.end());
  for (const auto& list : workspace_.collisions) values.insert(values.end(), list.begin(), list.end());
  if (wind_) wind_->append_rank_part(values);
  d.export_state(counts, values);
  const std::vector<std::uint64_t> sizes = d.gather_to_root(std::vector<std::uint64_t>{counts.size(), values.size()});
  const std::vector<std::uint64_t> all_counts = d.gather_to_root(counts);
  const std::vector<real> all_values = d.gather_to_root(values);
  const std::vector<real> max_overlap = d.gather_to_root(std::vector<real>{stats_.max_overlap});
  const std::vector<std::uint64_t> contacts = d.gather_to_root(std::vector<std::uint64_t>{stats_.contacts});

  std::vector<real> history;
  std::vector<std::vector<real>> collisions;
  if (d.rank() == 0) {
    // The list a serial run builds from these positions, and the springs on it.
    NeighborList nl = nl_;
    nl.build(at_positions(all, ref_x, ref_z), history, ref_skin);
    std::fill(history.begin(), history.end(), real(0));
    std::vector<real> no_wall(all.size(), 0);
    place_springs(nl, all.id, pair_springs, history, no_wall);
    // Every rank's collision log, as lists of their own.
    std::size_t c = 0, v = 0;
    for (int r = 0; r < d.ranks(); ++r) {
      const std::uint64_t* rc = all_counts.data() + c;
      const real* rv = all_values.data() + v;
      const std::size_t lists = rc[4], skip_values = 1 + rc[3];
      std::size_t at = 0;
      for (std::size_t l = 0; l < lists; ++l) {
        collisions.emplace_back(rv + skip_values + at, rv + skip_values + at + rc[5 + l]);
        at += rc[5 + l];
      }
      c += sizes[2 * static_cast<std::size_t>(r)];
      v += sizes[2 * static_cast<std::size_t>(r) + 1];
    }
  }
  // The wind's collective (its sums since the last solve, summed) before rank 0 writes anything:
  // after it no rank waits for another in this function, so a write that fails on rank 0 does
  // not leave the others waiting here.
  if (wind_) {
    StateOut w = s.group("wind");
    wind_->save_state(w);
  }
  s.put("time", time_);
  s.put("step", steps_);
  s.put("dt", p_.dt);
  s.put("grain_count", static_cast<std::uint64_t>(all.size()));
  s.put("contacts", std::accumulate(contacts.begin(), contacts.end(), std::uint64_t{0}));
  s.put("max_overlap", max_overlap.empty() ? real(0) : *std::max_element(max_overlap.begin(), max_overlap.end()));
  s.put("collision_speed", workspace_.collision_speed);
  s.put("sorts", sorts_);
  s.put("last_sort_step", last_sort_step_);
  StateOut grains = s.group("grains");
  grains.put("x", std::span<const real>(all.x));
  grains.put("z", std::span<const real>(all.z));
  grains.put("vx", std::span<const real>(all.vx));
  grains.put("vz", std::span<const real>(all.vz));
  grains.put("omega", std::span<const real>(all.omega));
  grains.put("fx", std::span<const real>(all.fx));
  grains.put("fz", std::span<const real>(all.fz));
  grains.put("torque", std::span<const real>(all.torque));
  grains.put("radius", std::span<const real>(all.radius));
  grains.put("inv_mass", std::span<const real>(all.inv_mass));
  grains.put("inv_inertia", std::span<const real>(all.inv_inertia));
  grains.put("fixed", std::span<const std::uint8_t>(all.fixed));
  grains.put("id", std::span<const std::uint64_t>(all.id));
  StateOut c = s.group("contacts");
  c.put("reference_x", std::span<const real>(ref_x));
  c.put("reference_z", std::span<const real>(ref_z));
  c.put("reference_skin", std::span<const real>(ref_skin));
  c.put("history", std::span<const real>(history));
  c.put("wall_history", std::span<const real>(wall));
  c.put("collisions", collisions);
  StateOut dom = s.group("domain");
  dom.put("ranks", static_cast<std::uint64_t>(d.ranks()));
  std::size_t cat = 0, vat = 0;
  for (int r = 0; r < d.ranks() && d.rank() == 0; ++r) {
    const std::size_t nc = sizes[2 * static_cast<std::size_t>(r)], nv = sizes[2 * static_cast<std::size_t>(r) + 1];
    StateOut part = dom.group(fmt::format("rank_{}", r));
    part.put("counts", std::span<const std::uint64_t>(all_counts.data() + cat, nc));
    part.put("values", std::span<const real>(all_values.data() + vat, nv));
    cat += nc;
    vat += nv;
  }
}

void Simulation::restore_distributed(const StateIn& s, const WindSettings* wind) {
  Domain& d = *domain_;
  if (p_.quiescent.enabled) throw std::invalid_argument("the quiescent bed (quiescent.enabled) runs on one rank only");
  if (s.has("quiescent")) s.fail("the checkpoint has a quiescent bed, which runs on one rank only");
  const real dt = s.get_real("dt");
  if (dt != p_.dt)
    s.fail(fmt::format("the checkpoint was written with dt = {:.17g}, the configuration gives dt = {:.17g}", dt,
                       p_.dt));
  const std::size_t n = static_cast<std::size_t>(s.get_uint("grain_count"));
  // Every grain, as a serial run reads them.
  Grains all;
  const StateIn grains = s.group("grains");
  for (auto [name, v] : {std::pair{"x", &all.x}, std::pair{"z", &all.z}, std::pair{"vx", &all.vx},
                         std::pair{"vz", &all.vz}, std::pair{"omega", &all.omega}, std::pair{"fx", &all.fx},
                         std::pair{"fz", &all.fz}, std::pair{"torque", &all.torque}, std::pair{"radius", &all.radius},
                         std::pair{"inv_mass", &all.inv_mass}, std::pair{"inv_inertia", &all.inv_inertia}})
    grains.get(name, *v, n);
  grains.get("fixed", all.fixed, n);
  grains.get("id", all.id, n);
  for (std::size_t i = 0; i < n; ++i)
    if (!(all.radius[i] > 0)) grains.fail(fmt::format("radius[{}] = {} is not a radius", i, all.radius[i]));
  time_ = s.get_real("time");
  steps_ = s.get_uint("step");
  workspace_.collision_speed = s.get_real("collision_speed");
  sorts_ = s.get_uint("sorts");
  last_sort_step_ = s.get_uint("last_sort_step");
  const StateIn contacts = s.group("contacts");
  std::vector<real> ref_x, ref_z, ref_skin, wall_all, history_all;
  contacts.get("reference_x", ref_x, n);
  contacts.get("reference_z", ref_z, n);
  if (contacts.has("reference_skin")) contacts.get("reference_skin", ref_skin, n);
  contacts.get("wall_history", wall_all, n);

  real rmax = 0.5;
  for (real r : all.radius) rmax = std::max(rmax, r);
  nl_.configure(p_.box.lx, p_.skin, rmax, p_.skin_max, p_.skin_time);
  d.configure(p_.box.lx, 2 * rmax + std::max(p_.skin, p_.skin_max));
  const auto global = index_of(all.id);
  auto global_index = [&](std::uint64_t id) {
    const auto it = global.find(id);
    if (it == global.end()) s.fail(fmt::format("grain id {} of a rank's part is not among the grains", id));
    return it->second;
  };

  Wind::RankSum rank_sum;
  rank_sum = [dom = domain_.get()](std::span<real> v) { dom->sum(v); };
  const std::string part_name = fmt::format("rank_{}", d.rank());
  const bool same_ranks = s.has("domain") && s.group("domain").get_uint("ranks") == static_cast<std::uint64_t>(d.ranks());
  if (same_ranks) {
    // This rank's part as it was: bit for bit.
    const StateIn part = s.group("domain").group(part_name);
    const std::vector<std::uint64_t> counts = part.get_uints("counts");
    const std::vector<real> values = part.get_reals("values");
    if (counts.size() < 5 || values.empty()) part.fail("the rank's part is truncated");
    const std::size_t local = counts[0], ghosts = counts[1], pairs = counts[3], lists = counts[4];
    if (counts.size() < 5 + lists + local || values.size() < 1 + pairs) part.fail("the rank's part is truncated");
    if (ghosts > local) part.fail(fmt::format("{} ghosts among {} grains", ghosts, local));
    std::vector<std::uint32_t> at(local);
    for (std::size_t k = 0; k < local; ++k) at[k] = global_index(counts[5 + lists + k]);
    Grains::Scratch scratch;
    g_ = all;
    g_.reorder(at, scratch);
    g_.ghosts = ghosts;
    nl_.build(at_positions(g_, picked(ref_x, at), picked(ref_z, at)), history_,
              ref_skin.empty() ? std::vector<real>{} : picked(ref_skin, at));
    if (nl_.pair_count() != pairs)
      part.fail(fmt::format("{} contact springs for a list of {} pairs", pairs, nl_.pair_count()));
    history_.assign(values.begin() + 1, values.begin() + 1 + static_cast<std::ptrdiff_t>(pairs));
    wall_history_ = picked(wall_all, at);
    stats_.contacts = static_cast<std::size_t>(counts[2]);
    stats_.max_overlap = values[0];
    std::size_t v = 1 + pairs;
    workspace_.collisions.clear();
    for (std::size_t l = 0; l < lists; ++l) {
      const std::size_t len = counts[5 + l];
      if (values.size() < v + len) part.fail("the rank's collision log is truncated");
      workspace_.collisions.emplace_back(values.begin() + static_cast<std::ptrdiff_t>(v),
                                         values.begin() + static_cast<std::ptrdiff_t>(v + len));
      v += len;
    }
    if (wind) {
      wind_ = std::make_unique<Wind>(*wind, p_.box.lx, p_.dt, p_.gravity, s.group("wind"), rank_sum);
      v += wind_->read_rank_part(std::span(values).subspan(v));
    }
    d.import_state(std::span(counts).subspan(5 + lists + local), std::span(values).subspan(v));
  } else {
    // Another number of ranks, or a serial run's checkpoint: the springs by id from the serial
    // list, the grains shared out by their positions at the last rebuild (where the running
    // decomposition shares them out too), ghosts from those positions.
    NeighborList serial = nl_;
    Grains built = at_positions(all, ref_x, ref_z);
    serial.build(built, history_all, ref_skin);
    contacts.get("history", history_all, serial.pair_count());
    ContactSprings springs;
    for (std::size_t i = 0; i < n; ++i)
      for (std::uint32_t k = serial.start()[i]; k < serial.start()[i + 1]; ++k) {
        if (history_all[k] == 0) continue;
        springs.id_a.push_back(all.id[i]);
        springs.id_b.push_back(all.id[serial.partner()[k]]);
        springs.spring.push_back(history_all[k]);
      }
    // skins ride along as a grain array (radius' slot is not touched by the domain): by id below
    std::vector<real> wall_built = wall_all;
    std::vector<std::uint32_t> new_index;
    ContactSprings none, arrived;  // (the first migrate: every grain here, nothing arrives)
    d.migrate(built, wall_built, new_index, none, arrived);
    d.add_ghosts(built, wall_built, new_index);
    std::vector<std::uint32_t> at(built.size());
    for (std::size_t k = 0; k < built.size(); ++k) at[k] = global_index(built.id[k]);
    g_ = all;
    Grains::Scratch scratch;
    g_.reorder(at, scratch);
    g_.ghosts = built.ghosts;
    nl_.build(built, history_, ref_skin.empty() ? std::vector<real>{} : picked(ref_skin, at));
    std::fill(history_.begin(), history_.end(), real(0));
    wall_history_ = picked(wall_all, at);
    std::vector<real> no_wall(g_.size(), 0);
    place_springs(nl_, g_.id, springs, history_, no_wall);
    stats_.contacts = static_cast<std::size_t>(s.get_uint("contacts"));
    stats_.max_overlap = s.get_real("max_overlap");
    workspace_.collisions.clear();
    if (d.rank() == 0) workspace_.collisions = contacts.get_lists("collisions");
    if (wind) {
      wind_ = std::make_unique<Wind>(*wind, p_.box.lx, p_.dt, p_.gravity, s.group("wind"), rank_sum);
      if (d.rank() != 0) wind_->clear_rank_part();  // rank 0 holds the total
    }
  }
  if (!wind && s.has("wind")) s.fail("the checkpoint has a wind state but the run has no wind");
  if (wind && !s.has("wind")) s.fail("the run has wind but the checkpoint has no wind state");
}

}  // namespace ripples
