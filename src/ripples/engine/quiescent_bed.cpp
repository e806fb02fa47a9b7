#include "ripples/engine/quiescent_bed.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "ripples/core/box.hpp"
#include "ripples/io/checkpoint.hpp"
#include "ripples/physics/pair_interaction.hpp"

namespace ripples {

namespace {
constexpr real kDepthBin = 0.5;          // [d] height of the bins of measure_depth
constexpr std::size_t kMaxDepthBins = 512;  // grains higher up share the top bin (their volume is above all others)
}  // namespace

void QuiescentBed::resize(std::size_t n) {
  held_.assign(n, 0);
  woken_.assign(n, 0);
  rest_.assign(n, 0);
  ref_fx_.assign(n, 0);
  ref_fz_.assign(n, 0);
  depth_.assign(n, 0);
  pending_.assign(n, 0);
  pending_count_ = 0;
  wake_pending_since_ = kNever;
  check_x_.assign(n, 0);
  check_z_.assign(n, 0);
  first_check_ = true;
  held_count_ = 0;
}

void QuiescentBed::measure_depth(const Grains& g, real lx) {
  const std::size_t n = g.size();
  const auto ncol = static_cast<std::size_t>(std::max<real>(1, std::floor(lx / p_.column)));
  const real inv_w = static_cast<real>(ncol) / lx;
  real zmax = 0;
  for (std::size_t i = 0; i < n; ++i)
    if (!g.fixed[i]) zmax = std::max(zmax, g.z[i]);
  const std::size_t nb = std::min(kMaxDepthBins, static_cast<std::size_t>(zmax / kDepthBin) + 1);
  auto bin_of = [&](real z) {
    const real b = std::max<real>(0, z / kDepthBin);
    return std::min(nb - 1, static_cast<std::size_t>(b));
  };
  auto column_of = [&](real x) { return std::min(ncol - 1, static_cast<std::size_t>(x * inv_w)); };
  column_volume_.assign(ncol * nb, 0);
  for (std::size_t i = 0; i < n; ++i)
    if (!g.fixed[i]) column_volume_[column_of(g.x[i]) * nb + bin_of(g.z[i])] += grain_volume(2 * g.radius[i]);
  // Each bin: the volume strictly above it in its column.
  for (std::size_t c = 0; c < ncol; ++c) {
    real above = 0;
    for (std::size_t b = nb; b-- > 0;) {
      const real v = column_volume_[c * nb + b];
      column_volume_[c * nb + b] = above;
      above += v;
    }
  }
  const real to_depth = 1 / ((lx / static_cast<real>(ncol)) * kBoxThickness * kPackedFraction);
  for (std::size_t i = 0; i < n; ++i) {
    if (g.fixed[i]) {
      depth_[i] = 0;
      continue;
    }
    const std::size_t c = column_of(g.x[i]), b = bin_of(g.z[i]);
    const std::size_t left = c == 0 ? ncol - 1 : c - 1, right = c + 1 == ncol ? 0 : c + 1;
    const real v = std::min({column_volume_[left * nb + b], column_volume_[c * nb + b], column_volume_[right * nb + b]});
    depth_[i] = v * to_depth;
  }
}

void QuiescentBed::mark(std::size_t i, std::uint8_t what, int cause, std::uint64_t step) {
  if (pending_[i]) return;
  pending_[i] = what;
  ++pending_count_;
  if (what == kWake) {
    ++wake_cause_[cause];
    if (wake_pending_since_ == kNever) wake_pending_since_ = step;
  }
}

void QuiescentBed::list_boundary(const Grains& g, const NeighborList& nl) {
  boundary_.clear();
  const auto& first = nl.first();
  const auto& partner = nl.partner();
  for (std::size_t k = 0; k < partner.size(); ++k) {
    const std::uint32_t i = first[k], j = partner[k];
    if (held_[i] && !held_[j] && !g.fixed[j]) boundary_.emplace_back(i, j);
    if (held_[j] && !held_[i] && !g.fixed[i]) boundary_.emplace_back(j, i);
  }
  listed_build_ = nl.build_count();
}

void QuiescentBed::after_forces(const Grains& g, const NeighborList& nl, real lx, real gravity, std::uint64_t step) {
  const std::size_t n = g.size();
  if (held_count_ > 0 && (rebase_ || step % p_.watch_every == 0)) {
    // Touched by a grain that moved.
    if (listed_build_ != nl.build_count()) list_boundary(g, nl);
    const real far2 = p_.wake_distance * p_.wake_distance;
    for (const auto& [h, a] : boundary_) {
      if (pending_[h]) continue;
      const real mx = min_image(g.x[a] - check_x_[a], lx), mz = g.z[a] - check_z_[a];
      if (mx * mx + mz * mz <= far2) continue;
      const real dx = min_image(g.x[h] - g.x[a], lx), dz = g.z[h] - g.z[a];
      const real reach = g.radius[h] + g.radius[a];
      if (dx * dx + dz * dz < reach * reach) mark(h, kWake, 0, step);
    }
    // The load of the awake neighbours (and of the wind where the column reaches the grain).
    for (std::size_t i = 0; i < n; ++i) {
      if (!held_[i]) continue;
      if (rebase_) {
        ref_fx_[i] = g.fx[i];
        ref_fz_[i] = g.fz[i];
        continue;
      }
      if (pending_[i]) continue;
      const real dx = g.fx[i] - ref_fx_[i], dz = g.fz[i] - ref_fz_[i];
      const real ref = std::sqrt(ref_fx_[i] * ref_fx_[i] + ref_fz_[i] * ref_fz_[i]);
      const real limit = p_.wake_load * (ref + g.mass(i) * gravity);
      if (dx * dx + dz * dz > limit * limit) mark(i, kWake, 1, step);
    }
  }
  rebase_ = false;
  if (step % p_.check_every != 0) return;
  measure_depth(g, lx);
  const real rest2 = p_.rest_distance * p_.rest_distance;
  for (std::size_t i = 0; i < n; ++i) {
    if (g.fixed[i]) continue;
    const real mx = min_image(g.x[i] - check_x_[i], lx), mz = g.z[i] - check_z_[i];
    check_x_[i] = g.x[i];
    check_z_[i] = g.z[i];
    if (held_[i]) {
      if (depth_[i] < p_.wake_depth) mark(i, kWake, 2, step);
      continue;
    }
    rest_[i] = !first_check_ && mx * mx + mz * mz < rest2 ? rest_[i] + 1 : 0;
    if (rest_[i] >= p_.rest_checks && depth_[i] >= p_.hold_depth) mark(i, kHold, 0, step);
  }
  first_check_ = false;
}

QuiescentEvents QuiescentBed::apply(Grains& g, real gravity) {
  QuiescentEvents ev;
  if (pending_count_ == 0) return ev;
  for (std::size_t i = 0; i < g.size(); ++i) {
    if (pending_[i] == kHold && !held_[i]) {
      g.vx[i] = g.vz[i] = g.omega[i] = 0;
      g.inv_mass[i] = g.inv_inertia[i] = 0;
      g.fx[i] = g.fz[i] = g.torque[i] = 0;
      held_[i] = 1;
      rest_[i] = 0;
      ++held_count_;
      ++holds_;
      ++ev.held;
    } else if (pending_[i] == kWake && held_[i]) {
      // Its masses back; at rest, the step's loads reset to its weight (first_half_step skipped
      // it: it was immobile).
      g.set_free_masses(i);
      g.fx[i] = 0;
      g.fz[i] = -gravity / g.inv_mass[i];
      g.torque[i] = 0;
      held_[i] = 0;
      woken_[i] = 1;
      rest_[i] = 0;
      --held_count_;
      ++wakes_;
      ++ev.woken;
    }
    pending_[i] = 0;
  }
  pending_count_ = 0;
  wake_pending_since_ = kNever;
  rebase_ = true;
  ++event_steps_;
  return ev;
}

void QuiescentBed::freeze(const Grains& g, const NeighborList& nl, std::span<const real> history,
                          std::span<const real> wall) {
  const auto& first = nl.first();
  const auto& partner = nl.partner();
  for (std::size_t k = 0; k < partner.size(); ++k) {
    const std::uint32_t i = first[k], j = partner[k];
    if (g.inv_mass[i] == 0 && g.inv_mass[j] == 0 && history[k] != 0) frozen_[key(g.id[i], g.id[j])] = history[k];
  }
  for (std::size_t i = 0; i < g.size(); ++i)
    if (held_[i] && wall[i] != 0) frozen_wall_[g.id[i]] = wall[i];
}

void QuiescentBed::thaw(const Grains& g, const NeighborList& nl, std::span<real> history, std::span<real> wall) {
  const auto& first = nl.first();
  const auto& partner = nl.partner();
  if (!frozen_.empty()) {
    for (std::size_t k = 0; k < partner.size(); ++k) {
      const std::uint32_t i = first[k], j = partner[k];
      if (!woken_[i] && !woken_[j]) continue;
      const auto it = frozen_.find(key(g.id[i], g.id[j]));
      if (it == frozen_.end()) continue;
      history[k] = it->second;
      frozen_.erase(it);
    }
  }
  for (std::size_t i = 0; i < g.size(); ++i) {
    if (!woken_[i]) continue;
    const auto it = frozen_wall_.find(g.id[i]);
    if (it == frozen_wall_.end()) continue;
    wall[i] = it->second;
    frozen_wall_.erase(it);
  }
}

void QuiescentBed::clear_woken() { std::fill(woken_.begin(), woken_.end(), 0); }

void QuiescentBed::reorder(std::span<const std::uint32_t> order) {
  auto apply = [&](auto& v) {
    auto out = v;
    for (std::size_t k = 0; k < order.size(); ++k) out[k] = v[order[k]];
    v.swap(out);
  };
  apply(held_);
  apply(woken_);
  apply(pending_);
  apply(rest_);
  apply(ref_fx_);
  apply(ref_fz_);
  apply(depth_);
  apply(check_x_);
  apply(check_z_);
  listed_build_ = ~std::uint64_t(0);  // indices changed: listed again
}

void QuiescentBed::append_kept_springs(ContactSprings& s) const {
  std::vector<std::pair<PairKey, real>> pairs(frozen_.begin(), frozen_.end());
  std::sort(pairs.begin(), pairs.end(),
            [](const auto& x, const auto& y) { return x.first.a != y.first.a ? x.first.a < y.first.a : x.first.b < y.first.b; });
  for (const auto& [k, v] : pairs) {
    s.id_a.push_back(k.a);
    s.id_b.push_back(k.b);
    s.spring.push_back(v);
  }
  std::vector<std::pair<std::uint64_t, real>> walls(frozen_wall_.begin(), frozen_wall_.end());
  std::sort(walls.begin(), walls.end());
  for (const auto& [id, v] : walls) {
    s.wall_id.push_back(id);
    s.wall_spring.push_back(v);
  }
}

void QuiescentBed::save_state(StateOut& s) const {
  s.put("held", std::span<const std::uint8_t>(held_));
  s.put("pending", std::span<const std::uint8_t>(pending_));
  s.put("wake_pending_since", wake_pending_since_);
  s.put("rest_checks", std::span<const std::uint64_t>(rest_));
  s.put("reference_fx", std::span<const real>(ref_fx_));
  s.put("reference_fz", std::span<const real>(ref_fz_));
  s.put("depth", std::span<const real>(depth_));
  s.put("check_x", std::span<const real>(check_x_));
  s.put("check_z", std::span<const real>(check_z_));
  s.put("first_check", static_cast<std::uint64_t>(first_check_));
  s.put("rebase", static_cast<std::uint64_t>(rebase_));
  s.put("holds", holds_);
  s.put("wakes", wakes_);
  s.put("event_steps", event_steps_);
  s.put("forced_rebuilds", forced_);
  s.put("wakes_touch", wake_cause_[0]);
  s.put("wakes_load", wake_cause_[1]);
  s.put("wakes_depth", wake_cause_[2]);
  // The kept springs, sorted by grain ids (the file does not depend on the hash table's order).
  ContactSprings kept;
  append_kept_springs(kept);
  s.put("frozen_id_a", std::span<const std::uint64_t>(kept.id_a));
  s.put("frozen_id_b", std::span<const std::uint64_t>(kept.id_b));
  s.put("frozen_spring", std::span<const real>(kept.spring));
  s.put("frozen_wall_id", std::span<const std::uint64_t>(kept.wall_id));
  s.put("frozen_wall_spring", std::span<const real>(kept.wall_spring));
}

void QuiescentBed::load_state(const StateIn& s, std::size_t n) {
  resize(n);
  s.get("held", held_, n);
  s.get("pending", pending_, n);
  wake_pending_since_ = s.get_uint("wake_pending_since");
  s.get("rest_checks", rest_, n);
  s.get("reference_fx", ref_fx_, n);
  s.get("reference_fz", ref_fz_, n);
  s.get("depth", depth_, n);
  s.get("check_x", check_x_, n);
  s.get("check_z", check_z_, n);
  first_check_ = s.get_uint("first_check") != 0;
  rebase_ = s.get_uint("rebase") != 0;
  holds_ = s.get_uint("holds");
  wakes_ = s.get_uint("wakes");
  event_steps_ = s.get_uint("event_steps");
  forced_ = s.get_uint("forced_rebuilds");
  wake_cause_[0] = s.get_uint("wakes_touch");
  wake_cause_[1] = s.get_uint("wakes_load");
  wake_cause_[2] = s.get_uint("wakes_depth");
  held_count_ = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (held_[i] > 1) s.fail(fmt::format("held[{}] = {} is neither 0 nor 1", i, held_[i]));
    held_count_ += held_[i];
    if (pending_[i] > kWake) s.fail(fmt::format("pending[{}] = {} is not an event", i, pending_[i]));
    pending_count_ += pending_[i] != 0;
  }
  const std::vector<std::uint64_t> id_a = s.get_uints("frozen_id_a"), id_b = s.get_uints("frozen_id_b");
  const std::vector<real> spring = s.get_reals("frozen_spring");
  if (id_b.size() != id_a.size() || spring.size() != id_a.size())
    s.fail(fmt::format("frozen_id_a, frozen_id_b and frozen_spring have {}, {} and {} values", id_a.size(),
                       id_b.size(), spring.size()));
  frozen_.clear();
  for (std::size_t k = 0; k < id_a.size(); ++k) frozen_[key(id_a[k], id_b[k])] = spring[k];
  const std::vector<std::uint64_t> wall_id = s.get_uints("frozen_wall_id");
  const std::vector<real> wall_spring = s.get_reals("frozen_wall_spring");
  if (wall_spring.size() != wall_id.size())
    s.fail(fmt::format("frozen_wall_id and frozen_wall_spring have {} and {} values", wall_id.size(),
                       wall_spring.size()));
  frozen_wall_.clear();
  for (std::size_t k = 0; k < wall_id.size(); ++k) frozen_wall_[wall_id[k]] = wall_spring[k];
}

}  // namespace ripples
