#include "ripples/neighbor/neighbor_list.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "ripples/core/box.hpp"

namespace ripples {

void NeighborList::configure(real lx, real skin, real max_radius) {
  lx_ = lx;
  skin_ = skin;
  max_radius_ = max_radius;
  cell_ = 2 * max_radius + skin;
  ncx_ = static_cast<std::int64_t>(std::floor(lx / cell_));
  if (ncx_ < 3)
    throw std::invalid_argument("neighbour grid: the box length must hold at least 3 cells");
  cell_x_ = lx / static_cast<real>(ncx_);
  inv_cell_x_ = 1 / cell_x_;
  inv_cell_ = 1 / cell_;
  x0_.clear();
}

std::int64_t NeighborList::cell_column(real x) const {
  const auto ix = static_cast<std::int64_t>(x * inv_cell_x_);
  return std::clamp<std::int64_t>(ix, 0, ncx_ - 1);
}

std::int64_t NeighborList::cell_row(real z) const { return static_cast<std::int64_t>(std::floor(z * inv_cell_)); }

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
  const auto ncx = static_cast<std::size_t>(ncx_);
  // 1. Cell of every grain; grains bucketed by column (counting sort along x), then by row within
  //    each column: order_ lists the grains cell by cell, column-major.
  grain_row_.resize(n);
  grain_column_.resize(n);
  column_begin_.assign(ncx + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    grain_column_[i] = static_cast<std::uint32_t>(cell_column(g.x[i]));
    grain_row_[i] = cell_row(g.z[i]);
    ++column_begin_[grain_column_[i] + 1];
  }
  for (std::size_t c = 0; c < ncx; ++c) column_begin_[c + 1] += column_begin_[c];
  order_.resize(n);
  fill_.assign(column_begin_.begin(), column_begin_.end() - 1);
  for (std::size_t i = 0; i < n; ++i) order_[fill_[grain_column_[i]]++] = static_cast<std::uint32_t>(i);
  // 2. Within a column, by row (a column holds tens of grains: insertion sort, stable, and nearly
  //    free when the grains are already sorted by cell), then the occupied cells of each column in
  //    increasing row: cell_row_, cell_begin_ (into order_), and column_cells_ (into the cells).
  cell_row_.clear();
  cell_begin_.clear();
  column_cells_.assign(ncx + 1, 0);
  for (std::size_t c = 0; c < ncx; ++c) {
    const std::uint32_t b = column_begin_[c], e = column_begin_[c + 1];
    for (std::uint32_t k = b + 1; k < e; ++k) {
      const std::uint32_t v = order_[k];
      std::uint32_t m = k;
      for (; m > b && grain_row_[order_[m - 1]] > grain_row_[v]; --m) order_[m] = order_[m - 1];
      order_[m] = v;
    }
    for (std::uint32_t k = b; k < e; ++k) {
      if (k == b || grain_row_[order_[k]] != grain_row_[order_[k - 1]]) {
        cell_row_.push_back(grain_row_[order_[k]]);
        cell_begin_.push_back(k);
      }
    }
    column_cells_[c + 1] = static_cast<std::uint32_t>(cell_row_.size());
  }
  cell_begin_.push_back(static_cast<std::uint32_t>(n));  // the end of the last cell

  // 3. Half list: for each grain, the grains of higher index in the 3x3 block of cells: in each of
  //    the three columns, the cells of rows iz-1..iz+1 are consecutive in column_cells_.
  std::swap(start_, old_start_);
  std::swap(partner_, old_partner_);
  old_history_.swap(history);
  start_.resize(n + 1);
  partner_.clear();
  for (std::size_t i = 0; i < n; ++i) {
    start_[i] = static_cast<std::uint32_t>(partner_.size());
    const std::int64_t ix = grain_column_[i], iz = grain_row_[i];
    const real xi = g.x[i], zi = g.z[i], ri = g.radius[i];
    const bool fixed_i = g.fixed[i] != 0;
    for (std::int64_t dx = -1; dx <= 1; ++dx) {
      std::int64_t cx = ix + dx;
      if (cx < 0) cx += ncx_;
      if (cx >= ncx_) cx -= ncx_;
      const std::int64_t* rows = cell_row_.data();
      const std::uint32_t cb = column_cells_[static_cast<std::size_t>(cx)], ce = column_cells_[static_cast<std::size_t>(cx) + 1];
      std::uint32_t c = static_cast<std::uint32_t>(std::lower_bound(rows + cb, rows + ce, iz - 1) - rows);
      for (; c < ce && rows[c] <= iz + 1; ++c) {
        for (std::uint32_t k = cell_begin_[c]; k < cell_begin_[c + 1]; ++k) {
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
  first_.resize(partner_.size());
  for (std::size_t i = 0; i < n; ++i)
    std::fill(first_.begin() + start_[i], first_.begin() + start_[i + 1], static_cast<std::uint32_t>(i));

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
  return bytes(column_begin_) + bytes(column_cells_) + bytes(cell_row_) + bytes(cell_begin_) + bytes(grain_column_) +
         bytes(grain_row_) + bytes(order_) + bytes(sort_key_) +
         bytes(fill_) + bytes(start_) + bytes(partner_) + bytes(first_) + bytes(old_start_) + bytes(old_partner_) +
         bytes(old_history_) + bytes(x0_) + bytes(z0_);
}

}  // namespace ripples
