// Verlet neighbour list built from a cell grid.
//
// Cells are squares of side >= 2 r_max + skin in the x-z plane, periodic in x. The grid is stored
// column by column: for each column along x, its occupied cells in increasing height, so time and
// memory are O(N + number of columns) whatever the height of the box (the tall, mostly empty box
// of the paper costs nothing per empty cell above the bed); there are never more columns than
// grains (wider ones in a sparse box), so that is O(N) whatever the length too; and a grain's neighbour cells are
// found by a short binary search in three columns that, with the grains sorted by cell, are hot
// in the cache (a hash table of the cells cost a cache miss per lookup: docs/performance.md). The list is a half list in CSR form: each pair once, stored
// under the grain of lower index, the partners of each grain sorted by index so that the contact
// history can be carried across rebuilds by a linear merge. Pairs of two immobile grains (zero
// inverse mass: fixed, or held by the quiescent bed) are left out.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "ripples/core/grains.hpp"

namespace ripples {

class NeighborList {
 public:
  // skin: extra distance beyond contact; the list stays valid while no grain has moved more than
  // its skin/2 since the last build. skin_max > skin: per-grain skins, skin_i = clamp(2 |v_i|
  // skin_time, skin, skin_max) from the velocities at each build, a pair (i, j) listed within
  // r_i + r_j + (skin_i + skin_j)/2 (valid while each grain moved less than its skin_i/2); the cells
  // are sized for skin_max. Otherwise every grain has the skin.
  void configure(real lx, real skin, real max_radius, real skin_max = 0, real skin_time = 0);

  // Rebuilds the list from the current positions. history (one value per pair) is carried over:
  // a pair present before and after keeps its value, a new pair starts at 0. skins: the grains'
  // skins, instead of those the velocities give (a restored checkpoint's list); empty: computed.
  void build(const Grains& g, std::vector<real>& history, std::span<const real> skins = {});
  // Cell column along x and cell row along z of a position (the grid of the last build() or
  // spatial_order(): columns of one cell's width, or wider when the box holds fewer grains than
  // that many columns).
  std::int64_t cell_column(real x) const;
  std::int64_t cell_row(real z) const;


  // Spatial sorting. order becomes the grains sorted by cell, column by column along x
  // and upwards within a column (ties by index): grains that touch end up close in memory, and
  // a contiguous block of indices is a slab of the box. order[k] = the grain to put at k.
  // count: sort the first count grains only (the grains a rank owns, before its ghosts).
  void spatial_order(const Grains& g, std::vector<std::uint32_t>& order, std::size_t count = SIZE_MAX);
  // Renames the grains of the current list and its history after a re-ordering (new_index[i]:
  // where grain i goes), keeping the pairs with a non-zero spring, so that the next build carries
  // the contact history over as usual. The list must be rebuilt before it is used again.
  // new_count: how many grains there are after (a rank's grains after an exchange with the other
  // ranks); a grain with new_index kDropped is gone, and its pairs with it.
  static constexpr std::uint32_t kDropped = UINT32_MAX;
  static constexpr std::size_t kSameCount = SIZE_MAX;
  void renumber(std::span<const std::uint32_t> new_index, std::vector<real>& history,
                std::size_t new_count = kSameCount);

  // CSR access: the partners of grain i are partner[start[i] .. start[i+1]).
  const std::vector<std::uint32_t>& start() const { return start_; }
  const std::vector<std::uint32_t>& partner() const { return partner_; }
  // first()[k]: the grain the pair k is stored under (i of the CSR), for loops over the pairs.
  const std::vector<std::uint32_t>& first() const { return first_; }
  std::size_t pair_count() const { return partner_.size(); }
  std::uint64_t build_count() const { return builds_; }
  real cell_size() const { return cell_; }
  real skin() const { return skin_; }
  // Each grain's skin at the last build, and (skin_i/2)^2: it has moved too far once its squared
  // displacement from its reference position exceeds this (first_half_step).
  const std::vector<real>& reference_skin() const { return grain_skin_; }
  const std::vector<real>& rebuild_limit2() const { return limit2_; }
  // The positions of the last build (the list is a function of them, the radii and the immobile
  // grains: a checkpoint saves them to rebuild the same list). Empty before the first build.
  const std::vector<real>& reference_x() const { return x0_; }
  const std::vector<real>& reference_z() const { return z0_; }
  // Heap memory held by the list and its cell table.
  std::size_t memory_bytes() const;

 private:
  real skin_max_ = 0, skin_time_ = 0;
  std::vector<real> grain_skin_, limit2_, cell_s_data_;
  real lx_ = 0, skin_ = 0, cell_ = 0, cell_x_ = 0, inv_cell_ = 0, inv_cell_x_ = 0;
  // Columns along x: ncx_full_ of one cell's width each (configure), fewer and wider when the
  // grains are fewer than that (fit_columns, at each build and spatial_order).
  std::int64_t ncx_ = 0, ncx_full_ = 0;
  void set_columns(std::int64_t ncx);
  void fit_columns(std::size_t n);
  real max_radius_ = 0;
  // The cell grid, column by column along x: the grains of column c are order_[column_begin_[c]
  // .. column_begin_[c+1]) sorted by row; its occupied cells are column_cells_[c] ..
  // column_cells_[c+1], each with its row and its first grain in order_ (cell_begin_).
  std::vector<std::uint32_t> column_begin_, column_cells_, cell_begin_, grain_column_, order_, fill_;
  std::vector<std::int64_t> cell_row_, grain_row_;
  std::vector<std::uint64_t> sort_key_;
  // The grains' positions, radii and fixed flags in the order of order_ (cell by cell), and each
  // thread's block of the list while it is built.
  std::vector<real> cell_x_data_, cell_z_data_, cell_r_data_;
  std::vector<std::uint8_t> cell_fixed_;
  std::vector<std::vector<std::uint32_t>> block_partners_;
  // CSR half list, and the previous one for the history merge.
  std::vector<std::uint32_t> start_, partner_, first_, old_start_, old_partner_;
  std::vector<real> old_history_;
  // Positions at the last build.
  std::vector<real> x0_, z0_;
  std::uint64_t builds_ = 0;
};

}  // namespace ripples
