#include "ripples/neighbor/neighbor_list.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "ripples/core/box.hpp"

namespace ripples {

namespace {
constexpr std::int64_t kEmpty = INT64_MIN;

std::uint64_t hash_key(std::int64_t key) {
  return static_cast<std::uint64_t>(key) * 0x9E3779B97F4A7C15ull;
}
}  // namespace

void NeighborList::configure(real lx, real skin, real max_radius) {
  lx_ = lx;
  skin_ = skin;
  max_radius_ = max_radius;
  cell_ = 2 * max_radius + skin;
  ncx_ = static_cast<std::int64_t>(std::floor(lx / cell_));
  if (ncx_ < 3)
    throw std::invalid_argument("neighbour grid: the box length must hold at least 3 cells");
  cell_x_ = lx / static_cast<real>(ncx_);
  x0_.clear();
}

std::uint32_t NeighborList::find_or_insert(std::int64_t key) {
  std::uint64_t s = (hash_key(key) >> 20) & mask_;
  while (keys_[s] != kEmpty && keys_[s] != key) s = (s + 1) & mask_;
  keys_[s] = key;
  return static_cast<std::uint32_t>(s);
}

std::int64_t NeighborList::find(std::int64_t key) const {
  std::uint64_t s = (hash_key(key) >> 20) & mask_;
  while (keys_[s] != kEmpty) {
    if (keys_[s] == key) return static_cast<std::int64_t>(s);
    s = (s + 1) & mask_;
  }
  return -1;
}

std::int64_t NeighborList::cell_column(real x) const {
  const auto ix = static_cast<std::int64_t>(x * (1 / cell_x_));
  return std::clamp<std::int64_t>(ix, 0, ncx_ - 1);
}

std::int64_t NeighborList::cell_row(real z) const { return static_cast<std::int64_t>(std::floor(z * (1 / cell_))); }

void NeighborList::spatial_order(const Grains& g, std::vector<std::uint32_t>& order) {
  const std::size_t n = g.size();
  sort_key_.resize(n);
  order.resize(n);
  constexpr std::int64_t kRowOffset = std::int64_t{1} << 31;  // rows below the floor sort first
  for (std::size_t i = 0; i < n; ++i) {
    const std::int64_t row = std::clamp<std::int64_t>(cell_row(g.z[i]) + kRowOffset, 0, 2 * kRowOffset - 1);
    sort_key_[i] = (static_cast<std::uint64_t>(cell_column(g.x[i])) << 32) | static_cast<std::uint64_t>(row);
    order[i] = static_cast<std::uint32_t>(i);
  }
  std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
    return sort_key_[a] < sort_key_[b] || (sort_key_[a] == sort_key_[b] && a < b);
  });
}

void NeighborList::renumber(std::span<const std::uint32_t> new_index, std::vector<real>& history) {
  const std::size_t n = new_index.size();
  if (start_.empty()) return;  // never built: no history to carry
  if (start_.size() != n + 1 || history.size() != partner_.size())
    throw std::logic_error("NeighborList::renumber: the list does not match the grains");
  // Counting sort of the springing pairs by their new lower index, into the old_* buffers.
  old_start_.assign(n + 1, 0);
  for (std::size_t i = 0; i < n; ++i)
    for (std::uint32_t k = start_[i]; k < start_[i + 1]; ++k)
      if (history[k] != 0) ++old_start_[std::min(new_index[i], new_index[partner_[k]]) + 1];
  for (std::size_t i = 0; i < n; ++i) old_start_[i + 1] += old_start_[i];
  old_partner_.resize(old_start_[n]);
  old_history_.resize(old_start_[n]);
  fill_.assign(old_start_.begin(), old_start_.end() - 1);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::uint32_t k = start_[i]; k < start_[i + 1]; ++k) {
      if (history[k] == 0) continue;
      const std::uint32_t a = new_index[i], b = new_index[partner_[k]];
      const std::uint32_t slot = fill_[std::min(a, b)]++;
      old_partner_[slot] = std::max(a, b);
      old_history_[slot] = history[k];
    }
  }
  // Partners sorted within each grain (a handful each: insertion sort), as build() expects.
  for (std::size_t i = 0; i < n; ++i) {
    for (std::uint32_t k = old_start_[i] + 1; k < old_start_[i + 1]; ++k) {
      const std::uint32_t p = old_partner_[k];
      const real h = old_history_[k];
      std::uint32_t m = k;
      for (; m > old_start_[i] && old_partner_[m - 1] > p; --m) {
        old_partner_[m] = old_partner_[m - 1];
        old_history_[m] = old_history_[m - 1];
      }
      old_partner_[m] = p;
      old_history_[m] = h;
    }
  }
  start_.swap(old_start_);
  partner_.swap(old_partner_);
  history.swap(old_history_);
  x0_.clear();  // stale: the next needs_rebuild() says yes
}

void NeighborList::build(const Grains& g, std::vector<real>& history) {
  const std::size_t n = g.size();
  // 1. Hash the occupied cells (table at most half full).
  std::size_t cap = 16;
  while (cap < 2 * n) cap <<= 1;
  mask_ = cap - 1;
  keys_.assign(cap, kEmpty);
  cell_count_.assign(cap, 0);
  cell_begin_.resize(cap);
  grain_slot_.resize(n);
  auto cell_ix = [&](real x) { return cell_column(x); };
  auto cell_iz = [&](real z) { return cell_row(z); };
  for (std::size_t i = 0; i < n; ++i) {
    const std::int64_t key = cell_iz(g.z[i]) * ncx_ + cell_ix(g.x[i]);
    const std::uint32_t s = find_or_insert(key);
    grain_slot_[i] = s;
    ++cell_count_[s];
  }
  // 2. Bucket the grains by cell (counting sort over the table).
  std::uint32_t acc = 0;
  for (std::size_t s = 0; s < cap; ++s) {
    cell_begin_[s] = acc;
    acc += cell_count_[s];
  }
  order_.resize(n);
  fill_.assign(cell_begin_.begin(), cell_begin_.end());
  for (std::size_t i = 0; i < n; ++i) order_[fill_[grain_slot_[i]]++] = static_cast<std::uint32_t>(i);

  // 3. Half list: for each grain, the grains of higher index in the 3x3 block of cells.
  std::swap(start_, old_start_);
  std::swap(partner_, old_partner_);
  old_history_.swap(history);
  start_.resize(n + 1);
  partner_.clear();
  for (std::size_t i = 0; i < n; ++i) {
    start_[i] = static_cast<std::uint32_t>(partner_.size());
    const std::int64_t ix = cell_ix(g.x[i]), iz = cell_iz(g.z[i]);
    const real xi = g.x[i], zi = g.z[i], ri = g.radius[i];
    const bool fixed_i = g.fixed[i] != 0;
    for (std::int64_t dz = -1; dz <= 1; ++dz) {
      for (std::int64_t dx = -1; dx <= 1; ++dx) {
        std::int64_t cx = ix + dx;
        if (cx < 0) cx += ncx_;
        if (cx >= ncx_) cx -= ncx_;
        const std::int64_t s = find((iz + dz) * ncx_ + cx);
        if (s < 0) continue;
        const std::uint32_t b = cell_begin_[s], e = b + cell_count_[s];
        for (std::uint32_t k = b; k < e; ++k) {
          const std::uint32_t j = order_[k];
          if (j <= i) continue;
          if (fixed_i && g.fixed[j]) continue;  // glued grains never interact with each other
          const real ddx = min_image(xi - g.x[j], lx_), ddz = zi - g.z[j];
          const real cut = ri + g.radius[j] + skin_;
          if (ddx * ddx + ddz * ddz < cut * cut) partner_.push_back(j);
        }
      }
    }
    std::sort(partner_.begin() + start_[i], partner_.end());
  }
  start_[n] = static_cast<std::uint32_t>(partner_.size());

  // 4. Carry the contact history over by merging the old and new sorted lists of each grain.
  history.assign(partner_.size(), 0);
  if (old_start_.size() == n + 1 && !old_history_.empty()) {
    for (std::size_t i = 0; i < n; ++i) {
      std::uint32_t a = old_start_[i], ae = old_start_[i + 1];
      for (std::uint32_t k = start_[i]; k < start_[i + 1] && a < ae; ++k) {
        while (a < ae && old_partner_[a] < partner_[k]) ++a;
        if (a < ae && old_partner_[a] == partner_[k]) history[k] = old_history_[a];
      }
    }
  }

  x0_.assign(g.x.begin(), g.x.end());
  z0_.assign(g.z.begin(), g.z.end());
  ++builds_;
}

bool NeighborList::needs_rebuild(const Grains& g) const {
  if (x0_.size() != g.size()) return true;
  const real limit2 = real(0.25) * skin_ * skin_;
  const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(g.size());
  bool moved = false;
#pragma omp parallel for schedule(static) if (n >= kParallelMinGrains) reduction(|| : moved)
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    const real dx = min_image(g.x[i] - x0_[i], lx_), dz = g.z[i] - z0_[i];
    moved = moved || (dx * dx + dz * dz > limit2);
  }
  return moved;
}

std::size_t NeighborList::memory_bytes() const {
  auto bytes = [](const auto& v) { return v.capacity() * sizeof(v[0]); };
  return bytes(keys_) + bytes(cell_count_) + bytes(cell_begin_) + bytes(grain_slot_) + bytes(order_) + bytes(sort_key_) +
         bytes(fill_) + bytes(start_) + bytes(partner_) + bytes(old_start_) + bytes(old_partner_) +
         bytes(old_history_) + bytes(x0_) + bytes(z0_);
}

}  // namespace ripples
