#if RIPPLES_WITH_MPI
#include "ripples/parallel/slab_domain.hpp"

#include <algorithm>
#include <bit>
#include <chrono>
#include <climits>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include <fmt/format.h>

#include "ripples/core/box.hpp"
#include "ripples/neighbor/neighbor_list.hpp"

namespace ripples {

namespace {

constexpr int kToLeft = 1, kToRight = 2;  // tags: the direction a message goes
constexpr std::size_t kFields = 14;       // numbers per grain sent at a rebuild
constexpr std::size_t kMotion = 5;        // per ghost at the other steps: x, z, vx, vz, omega

MPI_Datatype mpi_real() { return sizeof(real) == sizeof(double) ? MPI_DOUBLE : MPI_FLOAT; }

// An MPI count (an int), refused beyond INT_MAX rather than wrapped.
int mpi_count(std::size_t n) {
  if (n > static_cast<std::size_t>(INT_MAX))
    throw std::runtime_error(fmt::format("slab domain: a message of {} numbers is more than MPI's int counts hold", n));
  return static_cast<int>(n);
}

void pack(const Grains& g, const std::vector<real>& wall, std::size_t i, std::vector<double>& out) {
  const double v[kFields] = {g.x[i],      g.z[i],        g.vx[i],     g.vz[i],      g.omega[i],
                             g.fx[i],     g.fz[i],       g.torque[i], g.radius[i],  g.inv_mass[i],
                             g.inv_inertia[i], wall[i], static_cast<double>(g.fixed[i]),
                             std::bit_cast<double>(g.id[i])};
  out.insert(out.end(), v, v + kFields);
}

void append(Grains& g, std::vector<real>& wall, const double* v) {
  g.x.push_back(static_cast<real>(v[0]));
  g.z.push_back(static_cast<real>(v[1]));
  g.vx.push_back(static_cast<real>(v[2]));
  g.vz.push_back(static_cast<real>(v[3]));
  g.omega.push_back(static_cast<real>(v[4]));
  g.fx.push_back(static_cast<real>(v[5]));
  g.fz.push_back(static_cast<real>(v[6]));
  g.torque.push_back(static_cast<real>(v[7]));
  g.radius.push_back(static_cast<real>(v[8]));
  g.inv_mass.push_back(static_cast<real>(v[9]));
  g.inv_inertia.push_back(static_cast<real>(v[10]));
  wall.push_back(static_cast<real>(v[11]));
  g.fixed.push_back(static_cast<std::uint8_t>(v[12]));
  g.id.push_back(std::bit_cast<std::uint64_t>(v[13]));
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

SlabDomain::SlabDomain(MPI_Comm comm) {
  MPI_Comm_dup(comm, &comm_);
  MPI_Comm_rank(comm_, &rank_);
  MPI_Comm_size(comm_, &size_);
  if (size_ < 2) {  // (its own neighbour on both sides: every face grain its own ghost)
    MPI_Comm_free(&comm_);
    throw std::invalid_argument("a slab domain needs at least two ranks (one rank runs without a domain)");
  }
  left_ = (rank_ + size_ - 1) % size_;
  right_ = (rank_ + 1) % size_;
}

SlabDomain::~SlabDomain() {
  int finalized = 0;
  MPI_Finalized(&finalized);
  if (!finalized && comm_ != MPI_COMM_NULL) MPI_Comm_free(&comm_);
}

void SlabDomain::configure(real lx, real halo) {
  lx_ = lx;
  halo_ = halo;
}

int SlabDomain::owner_of(real x) const {
  const auto it = std::upper_bound(bounds_.begin() + 1, bounds_.end() - 1, x);
  return static_cast<int>(it - (bounds_.begin() + 1));
}

// Equal grain counts per slab from the initial positions (the same on every rank, so every rank
// finds the same faces); equal widths where that would make a slab narrower than two halos.
void SlabDomain::choose_bounds(const Grains& g) {
  const std::size_t n = g.size();
  const real min_width = 2 * halo_;
  const long most = std::max<long>(1, static_cast<long>(std::floor(lx_ / min_width)));
  if (lx_ / size_ < min_width)
    throw std::invalid_argument(fmt::format(
        "the box is too short for {} ranks: each rank's slab must be at least twice the interaction range "
        "({:.3g} d) wide, and domain.lx = {:.6g} d allows at most {}",
        size_, halo_, lx_, most == 1 ? std::string("one rank") : fmt::format("{} ranks", most)));
  std::vector<real> xs(g.x.begin(), g.x.end());
  std::sort(xs.begin(), xs.end());
  bounds_.assign(static_cast<std::size_t>(size_) + 1, 0);
  bounds_.back() = lx_;
  for (int r = 1; r < size_; ++r) {
    const std::size_t k = n * static_cast<std::size_t>(r) / static_cast<std::size_t>(size_);
    bounds_[static_cast<std::size_t>(r)] = n == 0 ? lx_ * r / size_ : (k == 0 ? xs[0] : real(0.5) * (xs[k - 1] + xs[k]));
  }
  bool narrow = false;
  for (int r = 0; r < size_; ++r) narrow |= bounds_[static_cast<std::size_t>(r) + 1] - bounds_[static_cast<std::size_t>(r)] < min_width;
  if (narrow)
    for (int r = 1; r < size_; ++r) bounds_[static_cast<std::size_t>(r)] = lx_ * static_cast<real>(r) / static_cast<real>(size_);
}

void SlabDomain::rebalance(const Grains& g) {
  if (!distributed_ || tolerance_ < 0) return;
  const auto t0 = std::chrono::steady_clock::now();
  const std::uint64_t mine = g.owned();
  std::vector<std::uint64_t> counts(static_cast<std::size_t>(size_));
  MPI_Allgather(&mine, 1, MPI_UINT64_T, counts.data(), 1, MPI_UINT64_T, comm_);
  std::uint64_t total = 0, most = 0;
  for (const std::uint64_t c : counts) total += c, most = std::max(most, c);
  const double mean = static_cast<double>(total) / size_;
  if (total == 0 || static_cast<double>(most) <= (1 + tolerance_) * mean) {
    traffic_.collective_seconds += seconds_since(t0);
    return;
  }
  // Every rank's grains along x, in bins of a quarter halo (integer counts: the same sum on every
  // rank), and the faces where the running count reaches r total / P.
  const auto bins = static_cast<std::size_t>(std::clamp(std::ceil(lx_ / (halo_ / 4)), 16.0, 65536.0));
  const real width = lx_ / static_cast<real>(bins);
  std::vector<std::uint64_t> hist(bins, 0);
  for (std::size_t i = 0; i < g.owned(); ++i)
    ++hist[std::min(bins - 1, static_cast<std::size_t>(std::max<real>(0, g.x[i] / width)))];
  MPI_Allreduce(MPI_IN_PLACE, hist.data(), mpi_count(bins), MPI_UINT64_T, MPI_SUM, comm_);
  std::vector<real> faces = bounds_;
  std::size_t j = 0;
  double below = 0;  // grains in bins [0, j)
  for (int r = 1; r < size_; ++r) {
    const double target = mean * r;
    while (j < bins && below + static_cast<double>(hist[j]) < target) below += static_cast<double>(hist[j++]);
    const real want = j < bins ? width * (static_cast<real>(j) + static_cast<real>((target - below) /
                                                                                   std::max<double>(1, hist[j])))
                               : lx_;
    const auto f = static_cast<std::size_t>(r);
    const real step = real(0.25) * std::min(bounds_[f] - bounds_[f - 1], bounds_[f + 1] - bounds_[f]);
    faces[f] = std::clamp(want, bounds_[f] - step, bounds_[f] + step);
  }
  bool narrow = false;
  for (std::size_t f = 0; f + 1 < faces.size(); ++f) narrow |= faces[f + 1] - faces[f] < 2 * halo_;
  if (!narrow) {  // (the same decision on every rank: the same numbers)
    bounds_ = std::move(faces);
    ++traffic_.rebalances;
  }
  traffic_.collective_seconds += seconds_since(t0);
}

void SlabDomain::exchange(bool known_sizes) {
  const auto t0 = std::chrono::steady_clock::now();
  if (!known_sizes) {
    std::uint64_t out[2] = {to_left_.size(), to_right_.size()}, in[2] = {0, 0};
    MPI_Request req[4];
    MPI_Irecv(&in[0], 1, MPI_UINT64_T, left_, kToRight, comm_, &req[0]);
    MPI_Irecv(&in[1], 1, MPI_UINT64_T, right_, kToLeft, comm_, &req[1]);
    MPI_Isend(&out[0], 1, MPI_UINT64_T, left_, kToLeft, comm_, &req[2]);
    MPI_Isend(&out[1], 1, MPI_UINT64_T, right_, kToRight, comm_, &req[3]);
    MPI_Waitall(4, req, MPI_STATUSES_IGNORE);
    from_left_.resize(in[0]);
    from_right_.resize(in[1]);
    traffic_.messages += 2;
    traffic_.bytes += 2 * sizeof(std::uint64_t);
  }
  MPI_Request req[4];
  MPI_Irecv(from_left_.data(), mpi_count(from_left_.size()), MPI_DOUBLE, left_, kToRight, comm_, &req[0]);
  MPI_Irecv(from_right_.data(), mpi_count(from_right_.size()), MPI_DOUBLE, right_, kToLeft, comm_, &req[1]);
  MPI_Isend(to_left_.data(), mpi_count(to_left_.size()), MPI_DOUBLE, left_, kToLeft, comm_, &req[2]);
  MPI_Isend(to_right_.data(), mpi_count(to_right_.size()), MPI_DOUBLE, right_, kToRight, comm_, &req[3]);
  MPI_Waitall(4, req, MPI_STATUSES_IGNORE);
  traffic_.messages += 2;
  traffic_.bytes += (to_left_.size() + to_right_.size()) * sizeof(double);
  traffic_.exchange_seconds += seconds_since(t0);
}

bool SlabDomain::rightwards(real x, std::uint64_t id) const {
  const real lo = bounds_[static_cast<std::size_t>(rank_)], hi = bounds_[static_cast<std::size_t>(rank_) + 1];
  const int o = owner_of(x);
  // Out through the nearer face (on two ranks both neighbours are the same rank).
  const bool right = std::fabs(min_image(x - hi, lx_)) < std::fabs(min_image(x - lo, lx_));
  if (o != (right ? right_ : left_))
    throw std::runtime_error(fmt::format(
        "rank {}: grain {} at x = {:.6g} d moved past a neighbouring slab (to rank {}) between two neighbour "
        "rebuilds; a grain moves at most half its skin between them",
        rank_, id, x, o));
  return right;
}

void SlabDomain::migrate(Grains& g, std::vector<real>& wall, std::vector<std::uint32_t>& new_index,
                         const ContactSprings& leaving, ContactSprings& arrived) {
  arrived = {};
  const std::size_t before = g.size(), owned = g.owned();
  new_index.assign(before, NeighborList::kDropped);
  keep_.clear();
  gone_.clear();
  if (!distributed_) {  // every grain, the same on every rank: keep this rank's
    choose_bounds(g);
    for (std::size_t i = 0; i < before; ++i)
      if (owner_of(g.x[i]) == rank_) keep_.push_back(static_cast<std::uint32_t>(i));
  } else {
    to_left_.clear();
    to_right_.clear();
    std::unordered_map<std::uint64_t, bool> way;  // id -> rightwards, of the grains that leave
    for (std::size_t i = 0; i < owned; ++i) {
      if (owner_of(g.x[i]) == rank_) {
        keep_.push_back(static_cast<std::uint32_t>(i));
        continue;
      }
      const bool right = rightwards(g.x[i], g.id[i]);
      way.emplace(g.id[i], right);
      pack(g, wall, i, right ? to_right_ : to_left_);
    }
    // Their springs, after the grains (3 numbers a spring): to where each of the pair's grains
    // that leaves goes (both ways when the two leave in opposite directions).
    springs_left_.clear();
    springs_right_.clear();
    for (std::size_t k = 0; k < leaving.spring.size(); ++k) {
      bool to[2] = {false, false};  // left, right
      for (const std::uint64_t id : {leaving.id_a[k], leaving.id_b[k]}) {
        const auto it = way.find(id);
        if (it != way.end()) to[it->second ? 1 : 0] = true;
      }
      for (int side = 0; side < 2; ++side) {
        if (!to[side]) continue;
        std::vector<double>& out = side ? springs_right_ : springs_left_;
        out.push_back(std::bit_cast<double>(leaving.id_a[k]));
        out.push_back(std::bit_cast<double>(leaving.id_b[k]));
        out.push_back(leaving.spring[k]);
      }
    }
  }
  for (std::size_t i = 0, k = 0; i < before; ++i) {  // the grains not kept, by id
    if (k < keep_.size() && keep_[k] == i) {
      ++k;
      continue;
    }
    gone_.emplace(g.id[i], static_cast<std::uint32_t>(i));
  }
  for (std::size_t k = 0; k < keep_.size(); ++k) new_index[keep_[k]] = static_cast<std::uint32_t>(k);
  g.ghosts = 0;
  g.reorder(keep_, scratch_);
  permute(wall, keep_, scratch_.r);
  if (!distributed_) {
    distributed_ = true;
    return;
  }
  // One message a neighbour: the number of grains, the grains, then their springs.
  for (auto [out, springs] : {std::pair{&to_left_, &springs_left_}, std::pair{&to_right_, &springs_right_}}) {
    out->insert(out->begin(), static_cast<double>(out->size() / kFields));
    out->insert(out->end(), springs->begin(), springs->end());
  }
  exchange(false);
  for (auto* in : {&from_left_, &from_right_}) {  // the springs split off, the count dropped
    const auto grains = in->empty() ? std::size_t{0} : static_cast<std::size_t>((*in)[0]);
    const std::size_t end = 1 + grains * kFields;
    if (in->empty() || in->size() < end || (in->size() - end) % 3 != 0)
      throw std::runtime_error(fmt::format("rank {}: a malformed migration message ({} numbers)", rank_, in->size()));
    for (std::size_t q = end; q < in->size(); q += 3) {
      arrived.id_a.push_back(std::bit_cast<std::uint64_t>((*in)[q]));
      arrived.id_b.push_back(std::bit_cast<std::uint64_t>((*in)[q + 1]));
      arrived.spring.push_back(static_cast<real>((*in)[q + 2]));
    }
    in->resize(end);
    in->erase(in->begin());
  }
  traffic_.from_left += from_left_.size() / kFields;
  traffic_.from_right += from_right_.size() / kFields;
  for (const auto* in : {&from_left_, &from_right_}) {
    for (std::size_t k = 0; k < in->size(); k += kFields) {
      const double* v = in->data() + k;
      const auto it = gone_.find(std::bit_cast<std::uint64_t>(v[13]));
      if (it != gone_.end()) new_index[it->second] = static_cast<std::uint32_t>(g.size());
      append(g, wall, v);
    }
  }
}

void SlabDomain::add_ghosts(Grains& g, std::vector<real>& wall, std::vector<std::uint32_t>& new_index) {
  const std::size_t owned = g.size();
  const real lo = bounds_[static_cast<std::size_t>(rank_)], hi = bounds_[static_cast<std::size_t>(rank_) + 1];
  send_left_.clear();
  send_right_.clear();
  to_left_.clear();
  to_right_.clear();
  for (std::size_t i = 0; i < owned; ++i) {
    // (slabs at least two halos wide: a grain is near one face at most)
    if (g.x[i] - lo < halo_) {
      send_left_.push_back(static_cast<std::uint32_t>(i));
      pack(g, wall, i, to_left_);
    } else if (hi - g.x[i] < halo_) {
      send_right_.push_back(static_cast<std::uint32_t>(i));
      pack(g, wall, i, to_right_);
    }
  }
  exchange(false);
  ghosts_from_left_ = from_left_.size() / kFields;
  ghosts_from_right_ = from_right_.size() / kFields;
  for (const auto* in : {&from_left_, &from_right_}) {
    for (std::size_t k = 0; k < in->size(); k += kFields) {
      const double* v = in->data() + k;
      const auto it = gone_.find(std::bit_cast<std::uint64_t>(v[13]));
      if (it != gone_.end() && !new_index.empty()) new_index[it->second] = static_cast<std::uint32_t>(g.size());
      append(g, wall, v);
    }
  }
  g.ghosts = ghosts_from_left_ + ghosts_from_right_;
  gone_.clear();
}

void SlabDomain::update_ghosts(Grains& g) {
  auto motion = [&](const std::vector<std::uint32_t>& idx, std::vector<double>& out) {
    out.resize(idx.size() * kMotion);
    double* o = out.data();
    for (const std::uint32_t i : idx) {
      *o++ = g.x[i];
      *o++ = g.z[i];
      *o++ = g.vx[i];
      *o++ = g.vz[i];
      *o++ = g.omega[i];
    }
  };
  motion(send_left_, to_left_);
  motion(send_right_, to_right_);
  from_left_.resize(ghosts_from_left_ * kMotion);
  from_right_.resize(ghosts_from_right_ * kMotion);
  exchange(true);
  std::size_t i = g.owned();
  for (const auto* in : {&from_left_, &from_right_}) {
    for (std::size_t k = 0; k < in->size(); k += kMotion, ++i) {
      const double* v = in->data() + k;
      g.x[i] = static_cast<real>(v[0]);
      g.z[i] = static_cast<real>(v[1]);
      g.vx[i] = static_cast<real>(v[2]);
      g.vz[i] = static_cast<real>(v[3]);
      g.omega[i] = static_cast<real>(v[4]);
    }
  }
}

bool SlabDomain::any(bool local) {
  const auto t0 = std::chrono::steady_clock::now();
  int v = local ? 1 : 0;
  MPI_Allreduce(MPI_IN_PLACE, &v, 1, MPI_INT, MPI_LOR, comm_);
  traffic_.collective_seconds += seconds_since(t0);
  return v != 0;
}

real SlabDomain::max(real local) {
  const auto t0 = std::chrono::steady_clock::now();
  MPI_Allreduce(MPI_IN_PLACE, &local, 1, mpi_real(), MPI_MAX, comm_);
  traffic_.collective_seconds += seconds_since(t0);
  return local;
}

// Gathered on rank 0, added there in rank order and broadcast: the same bits on every rank (an
// all-reduce may add in another order on each rank, and every rank must solve the same fluid
// column), and the same bits whatever algorithm or placement MPI picks for its reductions (the
// order of MPI_Reduce is only recommended to be fixed). The arrays are small: the wind's bins
// and Z(x)'s columns.
void SlabDomain::sum(std::span<real> v) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::size_t n = v.size();
  const int count = mpi_count(n);
  if (rank_ == 0) sum_buffer_.resize(n * static_cast<std::size_t>(size_));
  MPI_Gather(v.data(), count, mpi_real(), sum_buffer_.data(), count, mpi_real(), 0, comm_);
  if (rank_ == 0)
    for (int r = 1; r < size_; ++r) {
      const real* part = sum_buffer_.data() + n * static_cast<std::size_t>(r);
      for (std::size_t k = 0; k < n; ++k) v[k] += part[k];
    }
  MPI_Bcast(v.data(), count, mpi_real(), 0, comm_);
  traffic_.collective_seconds += seconds_since(t0);
}

Grains SlabDomain::gathered(const Grains& g, bool everywhere) const {
  std::vector<double> mine;
  mine.reserve(g.owned() * kFields);
  const std::vector<real> no_wall(g.owned(), 0);
  for (std::size_t i = 0; i < g.owned(); ++i) pack(g, no_wall, i, mine);
  const int count = mpi_count(mine.size());
  std::vector<int> counts(static_cast<std::size_t>(size_)), offsets(static_cast<std::size_t>(size_), 0);
  if (everywhere) MPI_Allgather(&count, 1, MPI_INT, counts.data(), 1, MPI_INT, comm_);
  else MPI_Gather(&count, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, comm_);
  std::vector<double> all;
  if (everywhere || rank_ == 0) {
    for (int r = 1; r < size_; ++r)
      offsets[static_cast<std::size_t>(r)] = mpi_count(static_cast<std::size_t>(offsets[static_cast<std::size_t>(r) - 1]) +
                                                static_cast<std::size_t>(counts[static_cast<std::size_t>(r) - 1]));
    all.resize(static_cast<std::size_t>(offsets.back()) + static_cast<std::size_t>(counts.back()));
  }
  if (everywhere)
    MPI_Allgatherv(mine.data(), count, MPI_DOUBLE, all.data(), counts.data(), offsets.data(), MPI_DOUBLE, comm_);
  else
    MPI_Gatherv(mine.data(), count, MPI_DOUBLE, all.data(), counts.data(), offsets.data(), MPI_DOUBLE, 0, comm_);
  Grains out;
  const std::size_t n = all.size() / kFields;
  // In id order: placed by id when the ids are 0..n-1 (a run's grains), sorted otherwise.
  std::vector<std::uint32_t> order(n, UINT32_MAX);
  bool dense = true;
  for (std::size_t k = 0; k < n && dense; ++k) {
    const auto id = std::bit_cast<std::uint64_t>(all[k * kFields + kFields - 1]);
    dense = id < n && order[id] == UINT32_MAX;
    if (dense) order[id] = static_cast<std::uint32_t>(k);
  }
  if (!dense) {
    std::iota(order.begin(), order.end(), 0u);
    std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
      return std::bit_cast<std::uint64_t>(all[a * kFields + kFields - 1]) <
             std::bit_cast<std::uint64_t>(all[b * kFields + kFields - 1]);
    });
  }
  out.reserve(n);
  std::vector<real> wall;
  wall.reserve(n);
  for (const std::uint32_t k : order) append(out, wall, all.data() + std::size_t{k} * kFields);
  return out;
}

namespace {
template <class T>
std::vector<T> gather_root(std::span<const T> v, MPI_Datatype type, MPI_Comm comm, int rank, int size) {
  const int count = mpi_count(v.size());
  std::vector<int> counts(static_cast<std::size_t>(size)), offsets(static_cast<std::size_t>(size), 0);
  MPI_Gather(&count, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, comm);
  std::vector<T> all;
  if (rank == 0) {
    for (int r = 1; r < size; ++r)
      offsets[static_cast<std::size_t>(r)] = mpi_count(static_cast<std::size_t>(offsets[static_cast<std::size_t>(r) - 1]) +
                                                static_cast<std::size_t>(counts[static_cast<std::size_t>(r) - 1]));
    all.resize(static_cast<std::size_t>(offsets.back()) + static_cast<std::size_t>(counts.back()));
  }
  MPI_Gatherv(v.data(), count, type, all.data(), counts.data(), offsets.data(), type, 0, comm);
  return all;
}
}  // namespace

std::vector<real> SlabDomain::gather_to_root(std::span<const real> v) const {
  return gather_root(v, mpi_real(), comm_, rank_, size_);
}

std::vector<std::uint64_t> SlabDomain::gather_to_root(std::span<const std::uint64_t> v) const {
  return gather_root(v, MPI_UINT64_T, comm_, rank_, size_);
}

// counts: ranks, the two send lists (length, then indices), the ghosts from each side;
// values: the slab faces.
void SlabDomain::export_state(std::vector<std::uint64_t>& counts, std::vector<real>& values) const {
  counts.push_back(static_cast<std::uint64_t>(size_));
  for (const auto* list : {&send_left_, &send_right_}) {
    counts.push_back(list->size());
    counts.insert(counts.end(), list->begin(), list->end());
  }
  counts.push_back(ghosts_from_left_);
  counts.push_back(ghosts_from_right_);
  values.insert(values.end(), bounds_.begin(), bounds_.end());
}

Domain::Used SlabDomain::import_state(std::span<const std::uint64_t> counts, std::span<const real> values) {
  std::size_t k = 0;
  auto next = [&]() -> std::uint64_t {
    if (k >= counts.size()) throw std::runtime_error("the domain's state in the checkpoint is truncated");
    return counts[k++];
  };
  if (next() != static_cast<std::uint64_t>(size_))
    throw std::runtime_error("the domain's state in the checkpoint was written on another number of ranks");
  for (auto* list : {&send_left_, &send_right_}) {
    const std::uint64_t n = next();
    list->clear();
    for (std::uint64_t q = 0; q < n; ++q) list->push_back(static_cast<std::uint32_t>(next()));
  }
  ghosts_from_left_ = static_cast<std::size_t>(next());
  ghosts_from_right_ = static_cast<std::size_t>(next());
  if (k != counts.size()) throw std::runtime_error("the domain's state in the checkpoint has numbers after its end");
  const std::size_t nb = static_cast<std::size_t>(size_) + 1;
  if (values.size() < nb) throw std::runtime_error("the domain's slab faces in the checkpoint are truncated");
  bounds_.assign(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(nb));
  distributed_ = true;
  return {k, nb};
}

}  // namespace ripples
#endif  // RIPPLES_WITH_MPI
