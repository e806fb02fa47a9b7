#include "ripples/neighbor/neighbor_list.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "ripples/core/box.hpp"
#include "ripples/core/threads.hpp"

namespace ripples {

void NeighborList::configure(real lx, real skin, real max_radius, real skin_max, real skin_time) {
  lx_ = lx;
  skin_ = skin;
  skin_max_ = skin_max > skin ? skin_max : skin;
  skin_time_ = skin_time;
  max_radius_ = max_radius;
  cell_ = 2 * max_radius + skin_max_;
  ncx_full_ = static_cast<std::int64_t>(std::floor(lx / cell_));
  if (ncx_full_ < 3)
    throw std::invalid_argument("neighbour grid: the box length must hold at least 3 cells");
  set_columns(ncx_full_);
  inv_cell_ = 1 / cell_;
  x0_.clear();
}

void NeighborList::set_columns(std::int64_t ncx) {
  ncx_ = ncx;
  cell_x_ = lx_ / static_cast<real>(ncx_);
  inv_cell_x_ = 1 / cell_x_;
}

void NeighborList::fit_columns(std::size_t n) {
  // No more columns than grains (and at least 3, so that the three searched are distinct): a
  // build costs O(n + columns), so a sparse box (a few grains in a long one) stays O(n). Columns
  // wider than a cell are still a valid grid; a bed (tens of grains per column) keeps one cell each.
  const auto want = std::clamp<std::int64_t>(static_cast<std::int64_t>(std::min<std::size_t>(n, 1u << 30)), 3,
                                              ncx_full_);
  if (want != ncx_) set_columns(want);
}

// Both clamp before converting to an integer: a grain thrown far out of the box (a state blowing
// up, before the fault checks see it at the end of the step) or a non-finite coordinate must not
// overflow the conversion.
std::int64_t NeighborList::cell_column(real x) const {
  const real c = x * inv_cell_x_;
  if (!(c >= 0)) return 0;  // NaN too
  if (c >= static_cast<real>(ncx_ - 1)) return ncx_ - 1;
  return static_cast<std::int64_t>(c);
}

std::int64_t NeighborList::cell_row(real z) const {
  constexpr real kFar = 0x1p62;  // rows beyond this are all one row; row +- 1 still fits
  const real r = std::floor(z * inv_cell_);
  if (std::isnan(r)) return 0;
  return static_cast<std::int64_t>(std::clamp<real>(r, -kFar, kFar));
}

void NeighborList::spatial_order(const Grains& g, std::vector<std::uint32_t>& order, std::size_t count) {
  const std::size_t n = std::min(count, g.size());
  fit_columns(n);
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

void NeighborList::renumber(std::span<const std::uint32_t> new_index, std::vector<real>& history,
                            std::size_t new_count) {
  const std::size_t n = new_index.size();  // before
  if (new_count == kSameCount) new_count = n;
  if (start_.empty()) return;  // never built: no history to carry
  if (start_.size() != n + 1 || history.size() != partner_.size())
    throw std::logic_error("NeighborList::renumber: the list does not match the grains");
  auto kept = [&](std::size_t i, std::uint32_t k) {
    return history[k] != 0 && new_index[i] != kDropped && new_index[partner_[k]] != kDropped;
  };
  // Counting sort of the springing pairs by their new lower index, into the old_* buffers.
  old_start_.assign(new_count + 1, 0);
  for (std::size_t i = 0; i < n; ++i)
    for (std::uint32_t k = start_[i]; k < start_[i + 1]; ++k)
      if (kept(i, k)) ++old_start_[std::min(new_index[i], new_index[partner_[k]]) + 1];
  for (std::size_t i = 0; i < new_count; ++i) old_start_[i + 1] += old_start_[i];
  old_partner_.resize(old_start_[new_count]);
  old_history_.resize(old_start_[new_count]);
  fill_.assign(old_start_.begin(), old_start_.end() - 1);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::uint32_t k = start_[i]; k < start_[i + 1]; ++k) {
      if (!kept(i, k)) continue;
      const std::uint32_t a = new_index[i], b = new_index[partner_[k]];
      const std::uint32_t slot = fill_[std::min(a, b)]++;
      old_partner_[slot] = std::max(a, b);
      old_history_[slot] = history[k];
    }
  }
  // Partners sorted within each grain (a handful each: insertion sort), as build() expects.
  for (std::size_t i = 0; i < new_count; ++i) {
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
  x0_.clear();  // stale: the next step sees no reference positions and rebuilds
}

void NeighborList::build(const Grains& g, std::vector<real>& history, std::span<const real> skins) {
  const std::size_t n = g.size();
  // 0. Each grain's skin and its rebuild limit (skin/2)^2.
  grain_skin_.resize(n);
  limit2_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    real s = skin_;
    if (skins.size() == n) {
      s = skins[i];
    } else if (skin_max_ > skin_) {
      const real v = std::sqrt(g.vx[i] * g.vx[i] + g.vz[i] * g.vz[i]);
      s = std::clamp<real>(2 * v * skin_time_, skin_, skin_max_);
    }
    grain_skin_[i] = s;
    const real half = real(0.5) * s;
    limit2_[i] = half * half;
  }
  fit_columns(n);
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

  // 3. The grains' data in cell order (contiguous reads in the search below).
  cell_x_data_.resize(n);
  cell_z_data_.resize(n);
  cell_r_data_.resize(n);
  cell_fixed_.resize(n);
  cell_s_data_.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    const std::uint32_t j = order_[k];
    cell_s_data_[k] = real(0.5) * grain_skin_[j];
    cell_x_data_[k] = g.x[j];
    cell_z_data_[k] = g.z[j];
    cell_r_data_[k] = g.radius[j];
    cell_fixed_[k] = g.inv_mass[j] == 0;  // immobile: fixed, or held (engine/quiescent_bed)
  }

  // 4. Half list: for each grain, the grains of higher index in the 3x3 block of cells (in each of
  //    the three columns the cells of rows iz-1..iz+1 are consecutive, and so are their grains in
  //    order_), partners sorted by index. Blocks of grains in parallel, each into a buffer of its
  //    own, then copied into place: the list is the same for any number of threads.
  std::swap(start_, old_start_);
  std::swap(partner_, old_partner_);
  old_history_.swap(history);
  start_.resize(n + 1);
  const int nt = team_size_for(n);
  if (block_partners_.size() < static_cast<std::size_t>(nt)) block_partners_.resize(static_cast<std::size_t>(nt));
  auto search = [&](std::size_t begin, std::size_t end, std::vector<std::uint32_t>& out) {
    out.clear();
    const std::int64_t* rows = cell_row_.data();
    for (std::size_t i = begin; i < end; ++i) {
      const auto s0 = static_cast<std::uint32_t>(out.size());
      start_[i] = s0;  // within the block; made global below
      const std::int64_t ix = grain_column_[i], iz = grain_row_[i];
      const real xi = g.x[i], zi = g.z[i], ri = g.radius[i], hi = real(0.5) * grain_skin_[i];
      const bool fixed_i = g.inv_mass[i] == 0;
      for (std::int64_t dx = -1; dx <= 1; ++dx) {
        std::int64_t cx = ix + dx;
        if (cx < 0) cx += ncx_;
        if (cx >= ncx_) cx -= ncx_;
        const std::uint32_t cb = column_cells_[static_cast<std::size_t>(cx)];
        const std::uint32_t ce = column_cells_[static_cast<std::size_t>(cx) + 1];
        auto c0 = static_cast<std::uint32_t>(std::lower_bound(rows + cb, rows + ce, iz - 1) - rows);
        std::uint32_t c1 = c0;
        while (c1 < ce && rows[c1] <= iz + 1) ++c1;
        for (std::uint32_t k = cell_begin_[c0], ke = cell_begin_[c1]; k < ke; ++k) {
          const std::uint32_t j = order_[k];
          if (j <= i) continue;
          if (fixed_i && cell_fixed_[k]) continue;  // immobile grains never interact with each other
          const real ddx = min_image(xi - cell_x_data_[k], lx_), ddz = zi - cell_z_data_[k];
          // (ri + rj) + (skin_i + skin_j)/2: with one skin for all, (ri + rj) + skin exactly
          const real cut = ri + cell_r_data_[k] + (hi + cell_s_data_[k]);
          if (ddx * ddx + ddz * ddz < cut * cut) out.push_back(j);
        }
      }
      // A handful of partners: insertion sort.
      for (std::uint32_t m = s0 + 1; m < out.size(); ++m) {
        const std::uint32_t v = out[m];
        std::uint32_t q = m;
        for (; q > s0 && out[q - 1] > v; --q) out[q] = out[q - 1];
        out[q] = v;
      }
    }
  };
  // 5. Carry the contact history over by merging the old and new sorted lists of each grain.
  const bool carry = old_start_.size() == n + 1 && !old_history_.empty();
  auto merge = [&](std::size_t begin, std::size_t end) {
    std::fill(history.begin() + start_[begin], history.begin() + start_[end], real(0));
    for (std::size_t i = begin; i < end; ++i) {
      std::fill(first_.begin() + start_[i], first_.begin() + start_[i + 1], static_cast<std::uint32_t>(i));
      if (!carry) continue;
      std::uint32_t a = old_start_[i], ae = old_start_[i + 1];
      for (std::uint32_t k = start_[i]; k < start_[i + 1] && a < ae; ++k) {
        while (a < ae && old_partner_[a] < partner_[k]) ++a;
        if (a < ae && old_partner_[a] == partner_[k]) history[k] = old_history_[a];
      }
    }
  };
  auto place = [&](std::size_t begin, std::size_t end, std::uint32_t base, const std::vector<std::uint32_t>& out) {
    for (std::size_t i = begin; i < end; ++i) start_[i] += base;
    std::copy(out.begin(), out.end(), partner_.begin() + base);
  };
  auto size_list = [&](std::size_t total) {
    start_[n] = static_cast<std::uint32_t>(total);
    partner_.resize(total);
    first_.resize(total);
    history.resize(total);
  };
  if (nt == 1) {
    search(0, n, block_partners_[0]);
    size_list(block_partners_[0].size());
    place(0, n, 0, block_partners_[0]);
    merge(0, n);
  } else {
#pragma omp parallel num_threads(nt)
    {
      // (no structured bindings: clang does not let an OpenMP region's nested constructs use them)
      const TeamMember me = team_member();
      const std::size_t t = me.t, team = me.team;
      const GrainBlock own = grain_block(n, t, team);
      const std::size_t begin = own.begin, end = own.end;
      search(begin, end, block_partners_[t]);
#pragma omp barrier
#pragma omp single
      {
        std::size_t total = 0;
        for (std::size_t u = 0; u < team; ++u) total += block_partners_[u].size();
        size_list(total);
      }  // (implicit barrier)
      std::size_t base = 0;
      for (std::size_t u = 0; u < t; ++u) base += block_partners_[u].size();
      place(begin, end, static_cast<std::uint32_t>(base), block_partners_[t]);
#pragma omp barrier
      merge(begin, end);
    }
  }

  x0_.assign(g.x.begin(), g.x.end());
  z0_.assign(g.z.begin(), g.z.end());
  ++builds_;
}

std::size_t NeighborList::memory_bytes() const {
  auto bytes = [](const auto& v) { return v.capacity() * sizeof(v[0]); };
  return bytes(column_begin_) + bytes(column_cells_) + bytes(cell_row_) + bytes(cell_begin_) + bytes(grain_column_) +
         bytes(grain_row_) + bytes(order_) + bytes(sort_key_) +
         bytes(fill_) + bytes(start_) + bytes(partner_) + bytes(first_) + bytes(old_start_) + bytes(old_partner_) +
         bytes(old_history_) + bytes(x0_) + bytes(z0_) + bytes(cell_x_data_) + bytes(cell_z_data_) +
         bytes(cell_r_data_) + bytes(cell_fixed_) + bytes(cell_s_data_) + bytes(grain_skin_) + bytes(limit2_) + [&] {
           std::size_t b = 0;
           for (const auto& v : block_partners_) b += bytes(v);
           return b;
         }();
}

}  // namespace ripples
