#include "ripples/core/box.hpp"
#include "ripples/fluid/wind.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

#include "ripples/core/clones.hpp"
#include "ripples/core/threads.hpp"
#include "ripples/io/checkpoint.hpp"
#include "ripples/physics/bed_elevation.hpp"
#include "ripples/physics/coupled_column.hpp"
#include "ripples/physics/pair_interaction.hpp"
#include "ripples/physics/sphere_slab.hpp"

namespace ripples {

real WindParams::rho_f() const { return real(6 / M_PI) / density_ratio; }
real WindParams::nu() const { return std::sqrt(density_ratio - 1) / reynolds; }
real WindParams::shields() const { return u_star * u_star / (density_ratio - 1); }

Wind::Wind(const WindSettings& cfg, real lx, real height, real phi_b, real bed_surface, real dt,
           real gravity, const Grains& g, real t_on, RankSum rank_sum)
    : cfg_(cfg), params_(cfg.control), forcing_(cfg.forcing), lx_(lx), phi_b_(phi_b), gravity_(gravity), t_on_(t_on),
      rank_sum_(std::move(rank_sum)) {
  fluid_ = {params_.rho_f(), params_.nu(), cfg.kappa, cfg.mixing_length_rc, cfg.mixing_length_seed};
  drag_ = {params_.rho_f(), params_.nu()};
  weight_ = std::min<real>(1, static_cast<real>(cfg.solve_every) * dt / cfg.averaging_time);
  z_bottom_ = std::max<real>(0, bed_surface - cfg.column_depth);
  const real span = height - z_bottom_;
  const std::size_t n = span > 0 ? fluid_grid_size(cfg.dz, cfg.z_uniform, cfg.stretch, span) : 0;
  if (n < 3)
    throw std::runtime_error(fmt::format(
        "wind: the fluid column from z = {} d (wind.column_depth = {} below the bed surface at {} d) "
        "to domain.height = {} d has room for {} grid nodes; it needs at least 3 (wind.dz = {})",
        z_bottom_, cfg.column_depth, bed_surface, height, n, cfg.dz));
  z_.resize(n);
  fill_fluid_grid(cfg.dz, cfg.z_uniform, cfg.stretch, span, z_.data(), n);
  n_uniform_ = std::min(n - 1, fluid_grid_uniform_nodes(cfg.dz, cfg.z_uniform, cfg.stretch, span));
  inv_dz_ = 1 / cfg.dz;
  for (real& zk : z_) zk += z_bottom_;
  z_uniform_top_ = z_[n_uniform_ - 1];
  for (auto* v : {&u_, &l_, &tau_p_, &tau_f_, &dtau_f_, &slope_sum_, &intercept_sum_, &volume_sum_,
                  &slope_avg_, &intercept_avg_, &phi_avg_, &applied_sum_})
    v->assign(n, 0);
  const auto ncol = std::max<std::size_t>(1, static_cast<std::size_t>(std::llround(lx / cfg.bed_dx)));
  column_volume_.assign(ncol, 0);
  bed_now_.assign(ncol, 0);
  bed_z_.assign(ncol, 0);
  measure_bed(g, true);
  u_star_now_ = u_star_at(t_on);
  update_cell_fluid();  // the fluid at rest
  // Start-up: the grains as they are, the drag linearised about the current profile; repeated,
  // this is Newton's method on the coupled column.
  for (int it = 0; it < kStartIterations; ++it) {
    sample_all(g, 1);
    solve();
  }
}

// The per-node arrays of the state, by name (one list saves and loads them).
template <class Self, class F>
void Wind::node_arrays(Self& w, F&& f) {
  f("u", w.u_);
  f("l", w.l_);
  f("tau_p", w.tau_p_);
  f("tau_f", w.tau_f_);
  f("dtau_f", w.dtau_f_);
  f("slope_sum", w.slope_sum_);
  f("intercept_sum", w.intercept_sum_);
  f("volume_sum", w.volume_sum_);
  f("slope_avg", w.slope_avg_);
  f("intercept_avg", w.intercept_avg_);
  f("phi_avg", w.phi_avg_);
  f("applied_sum", w.applied_sum_);
}

void Wind::save_state(StateOut& s) const {
  // Several ranks: the sums since the last solve are each rank's own part; the state holds their
  // total (each rank's part goes into its own group: append_rank_part). The totals first, before
  // anything is written, so that a write that fails on the writing rank leaves no other rank
  // waiting in this collective.
  std::vector<std::pair<const std::vector<real>*, std::vector<real>>> totals;
  if (rank_sum_)
    rank_part_arrays(*this, [&](const char*, const std::vector<real>& v) {
      totals.emplace_back(&v, v);
      rank_sum_(totals.back().second);
    });
  s.put("u_star", params_.u_star);
  s.put("ramp_time", forcing_.ramp_time);
  s.put("spin_up_u_star", forcing_.spin_up_u_star);
  s.put("spin_up_time", forcing_.spin_up_time);
  s.put("phi_b", phi_b_);
  s.put("t_on", t_on_);
  s.put("u_star_now", u_star_now_);
  s.put("z_bottom", z_bottom_);
  s.put("n_uniform", static_cast<std::uint64_t>(n_uniform_));
  s.put("top_cell", static_cast<std::uint64_t>(top_cell_));
  s.put("applied_steps", applied_steps_);
  s.put("steps_since_solve", steps_since_solve_);
  s.put("solves", solves_);
  s.put("shots", shots_);
  s.put("z", std::span<const real>(z_));
  s.put("bed_z", std::span<const real>(bed_z_));
  node_arrays(*this, [&](const char* name, const std::vector<real>& v) {
    const std::vector<real>* out = &v;
    for (const auto& [of, total] : totals)
      if (of == &v) out = &total;
    s.put(name, std::span<const real>(*out));
  });
}

// The sums since the last solve, by name: each rank's part of the total with several ranks.
template <class Self, class F>
void Wind::rank_part_arrays(Self& w, F&& f) {
  f("slope_sum", w.slope_sum_);
  f("intercept_sum", w.intercept_sum_);
  f("volume_sum", w.volume_sum_);
  f("applied_sum", w.applied_sum_);
}

void Wind::append_rank_part(std::vector<real>& out) const {
  rank_part_arrays(*this, [&](const char*, const std::vector<real>& v) { out.insert(out.end(), v.begin(), v.end()); });
}

std::size_t Wind::read_rank_part(std::span<const real> in) {
  std::size_t k = 0;
  rank_part_arrays(*this, [&](const char* name, std::vector<real>& v) {
    if (in.size() < k + v.size())
      throw std::runtime_error(fmt::format("the wind's {} of this rank in the checkpoint is truncated", name));
    std::copy(in.begin() + static_cast<std::ptrdiff_t>(k), in.begin() + static_cast<std::ptrdiff_t>(k + v.size()), v.begin());
    k += v.size();
  });
  return k;
}

void Wind::clear_rank_part() {
  rank_part_arrays(*this, [](const char*, std::vector<real>& v) { std::fill(v.begin(), v.end(), real(0)); });
}

Wind::Wind(const WindSettings& cfg, real lx, real dt, real gravity, const StateIn& s, RankSum rank_sum)
    : cfg_(cfg), params_(cfg.control), lx_(lx), gravity_(gravity), rank_sum_(std::move(rank_sum)) {
  params_.u_star = s.get_real("u_star");
  forcing_.ramp_time = s.get_real("ramp_time");
  // (Checkpoints written before the spin-up existed have none.)
  forcing_.spin_up_u_star = s.has("spin_up_u_star") ? s.get_real("spin_up_u_star") : 0;
  forcing_.spin_up_time = s.has("spin_up_time") ? s.get_real("spin_up_time") : 0;
  fluid_ = {params_.rho_f(), params_.nu(), cfg.kappa, cfg.mixing_length_rc, cfg.mixing_length_seed};
  drag_ = {params_.rho_f(), params_.nu()};
  weight_ = std::min<real>(1, static_cast<real>(cfg.solve_every) * dt / cfg.averaging_time);
  phi_b_ = s.get_real("phi_b");
  t_on_ = s.get_real("t_on");
  u_star_now_ = s.get_real("u_star_now");
  z_bottom_ = s.get_real("z_bottom");
  n_uniform_ = static_cast<std::size_t>(s.get_uint("n_uniform"));
  top_cell_ = static_cast<std::size_t>(s.get_uint("top_cell"));
  applied_steps_ = s.get_uint("applied_steps");
  steps_since_solve_ = s.get_uint("steps_since_solve");
  solves_ = s.get_uint("solves");
  shots_ = s.get_uint("shots");
  z_ = s.get_reals("z");
  const std::size_t n = z_.size();
  if (n < 3 || n_uniform_ < 1 || n_uniform_ > n - 1 || top_cell_ > n - 1)
    s.fail(fmt::format("a fluid grid of {} nodes with {} uniform and top cell {} is not a valid wind state", n,
                       n_uniform_, top_cell_));
  node_arrays(*this, [&](const char* name, std::vector<real>& v) { s.get(name, v, n); });
  const auto ncol = std::max<std::size_t>(1, static_cast<std::size_t>(std::llround(lx / cfg.bed_dx)));
  s.get("bed_z", bed_z_, ncol);
  column_volume_.assign(ncol, 0);
  bed_now_.assign(ncol, 0);
  inv_dz_ = 1 / cfg.dz;
  z_uniform_top_ = z_[n_uniform_ - 1];
  update_cell_fluid();
}

void Wind::discard_samples() {
  for (auto* v : {&slope_sum_, &intercept_sum_, &volume_sum_, &applied_sum_}) std::fill(v->begin(), v->end(), 0);
  steps_since_solve_ = 0;
  applied_steps_ = 0;
}

void Wind::set_u_star(real u_star) {
  params_.u_star = u_star;
  forcing_.ramp_time = 0;
  forcing_.spin_up_time = forcing_.spin_up_u_star = 0;
}

void Wind::reset_measured_stress() {
  std::fill(applied_sum_.begin(), applied_sum_.end(), 0);
  applied_steps_ = 0;
}

std::vector<real> Wind::measured_tau_p() const {
  std::vector<real> tau(z_.size(), 0);
  std::vector<real> applied = applied_sum_;
  if (rank_sum_) rank_sum_(applied);
  const real norm = 1 / (lx_ * kBoxThickness * static_cast<real>(std::max<std::uint64_t>(applied_steps_, 1)));
  real above = 0;
  for (std::size_t k = z_.size(); k-- > 0;) {
    above += applied[k];
    tau[k] = above * norm;
  }
  return tau;
}

real Wind::u_star_at(real t) const {
  const real since = t - t_on_;
  if (since < forcing_.spin_up_time) return forcing_.spin_up_u_star;
  if (forcing_.ramp_time <= 0 || since >= forcing_.ramp_time) return params_.u_star;
  return params_.u_star * std::max<real>(since, 0) / forcing_.ramp_time;
}

namespace {

// Z(x): bed_elevation_at (physics/bed_elevation.hpp), with n / lx computed once.
inline real bed_elevation_scaled(const real* z_col, std::size_t n, real inv_dx, real x) {
  return bed_elevation_at_column(z_col, n, x * inv_dx - real(0.5));
}

// The first pass of Wind::apply_forces over grains [begin, end): zeta = z - Z(x) of every grain
// into zeta_out, and on every free grain (im > 0) wholly below the column (zeta + r <= z_bottom)
// the drag on its own velocity and the buoyancy, added to (fx, fz) (0 added to the others).
// Straight-line code that GCC vectorises (gathers of Z). Cloned (core/clones.hpp). The grains in
// the column are left to the second pass, column_force.
RIPPLES_CLONES
void deep_forces(std::ptrdiff_t begin, std::ptrdiff_t end, const real* __restrict x, const real* __restrict z,
                 const real* __restrict vx, const real* __restrict vz, const real* __restrict radius,
                 const real* __restrict im, real* __restrict fx, real* __restrict fz, real* __restrict zeta_out,
                 const real* __restrict bed_z, std::size_t ncol, real inv_dx, bool following, real z_bottom,
                 const DragParams drag, real rho_g) {
  const real follow = following ? 1 : 0;  // Z(x) times 1 is Z(x), times 0 is 0: no branch in the loop
  for (std::ptrdiff_t i = begin; i < end; ++i) {
    const real zb = follow * bed_elevation_scaled(bed_z, ncol, inv_dx, x[i]);
    const real zeta = z[i] - zb;
    zeta_out[i] = zeta;
    const real r = radius[i];
    const bool deep = (zeta + r <= z_bottom) & (im[i] > 0);
    const real dia = 2 * r;
    const Force2 f = still_fluid_force(drag_constants(drag, dia), 0, vx[i], vz[i], grain_volume(dia) * rho_g);
    // (Added as zero elsewhere: GCC does not vectorise two selects of the form a = c ? a + b : a.)
    const real ax = deep ? f.x : real(0), az = deep ? f.z : real(0);
    fx[i] += ax;
    fz[i] += az;
  }
}

}  // namespace

// Most of the bed's grains lie wholly below the fluid column (zeta + r <= z_bottom): there u = 0,
// so no cells to visit and nothing to bin, only the drag on the grain's own velocity and the
// buoyancy (deep_forces). What that and zeta need, copied out of the Wind so that a loop storing
// forces keeps it in registers (a store through a real* could otherwise alias the Wind's members).
struct Wind::Deep {
  const real* bed_z;
  std::size_t ncol;
  real inv_bed_dx;
  bool bed_following;
  real z_bottom;
  DragParams drag;
  real rho_g;  // rho_f g (buoyancy per volume)

  real zeta(real x, real z) const {
    return z - (bed_following ? bed_elevation_scaled(bed_z, ncol, inv_bed_dx, x) : 0);
  }
};

// Inline for the uniform part of the grid (where the grains are); a search above it.
inline std::size_t Wind::cell_of(real zeta) const {
  if (zeta <= z_bottom_) return 0;
  if (zeta < z_uniform_top_) return std::min(z_.size() - 2, static_cast<std::size_t>((zeta - z_bottom_) * inv_dz_));
  return cell_above_uniform(zeta);
}

std::size_t Wind::cell_above_uniform(real zeta) const {
  const std::size_t n = z_.size();
  if (zeta >= z_[n - 1]) return n - 2;
  return static_cast<std::size_t>(std::upper_bound(z_.begin(), z_.end(), zeta) - z_.begin()) - 1;
}

void Wind::update_cell_fluid() {
  const std::size_t n = z_.size();
  cell_fluid_.resize(2 * (n - 1));
  for (std::size_t k = 0; k + 1 < n; ++k) {
    cell_fluid_[2 * k] = real(0.5) * (u_[k] + u_[k + 1]);
    cell_fluid_[2 * k + 1] = dtau_f_[k];
  }
}

Force2 Wind::column_force(const Grains& g, std::size_t i, real zeta, real* slope, real* intercept, real* volume,
                          real* applied) const {
  const real r = g.radius[i], dia = 2 * r;
  const real vol = grain_volume(dia);
  const real buoyancy = vol * (fluid_.rho_f * gravity_);  // as deep_forces
  const DragConstants dc = drag_constants(drag_, dia);
  const real z_top = z_.back();
  if (!(zeta + r > z_bottom_ && zeta - r < z_top)) {  // below the column (u = 0) or above it
    return still_fluid_force(dc, zeta > z_bottom_ ? u_.back() : 0, g.vx[i], g.vz[i], buoyancy);
  }
  // The grain sees the fluid velocity averaged over its volume, cell by cell (u = 0 for the part
  // below the column). That is the velocity at its centre to O(d^2 u''), and it makes the
  // linearised drag binned per cell below exactly the drag the coupled solve integrates.
  // The slab volume of cell k is cut(z_k+1 - zeta) - cut(z_k - zeta): one evaluation per plane.
  const std::size_t k0 = cell_of(zeta - r), k1 = cell_of(zeta + r);
  const SphereCut cut(r);
  const real* zk = z_.data();
  const real* cf = cell_fluid_.data();
  // The slab volumes are needed twice (here and for the binning below): kept for up to
  // kMaxCachedCells cells, recomputed beyond (only with a grid much finer than the grains).
  real parts[kMaxCachedCells];
  const bool cached = k1 - k0 < kMaxCachedCells;
  // The planes z_k0+1 .. z_k1 cut the sphere (to rounding): only the first and the last need the
  // clamp.
  real u = 0, dtau = 0;
  real below = cut(zk[k0] - zeta);
  auto take = [&](std::size_t k, real next) {  // cell k, from `below` to the plane cut at `next`
    const real part = next - below;
    below = next;
    if (cached) parts[k - k0] = part;
    u += part * cf[2 * k];
    dtau += part * cf[2 * k + 1];
  };
  for (std::size_t k = k0; k < k1; ++k) take(k, cut.inside(zk[k + 1] - zeta));
  take(k1, cut(zk[k1 + 1] - zeta));
  // The part above the top node sees the wind there (the part below the column, none); `below` is
  // now the cut at z_k1+1, exactly cut(r) unless the grain reaches above the top node.
  u += (cut(r) - below) * u_.back();
  u /= vol;
  const real dux = u - g.vx[i], duz = -g.vz[i];
  const DragAndSlope ds = drag_force_and_slope(dc, dux, duz);
  // Horizontal Archimedes force: the stress gradient integrated over the grain's volume.
  const real fx = ds.force.x + dtau;
  const real s = ds.slope, b = ds.force.x - s * u;
  // Binned per unit volume of the grain.
  const real inv_vol = 1 / vol;
  const real sv = s * inv_vol, bv = b * inv_vol, fv = fx * inv_vol;
  if (cached) {
    if (applied) {
      for (std::size_t k = k0; k <= k1; ++k) {
        const real part = parts[k - k0];
        slope[k] += part * sv;
        intercept[k] += part * bv;
        volume[k] += part;
        applied[k] += part * fv;
      }
    } else {
      for (std::size_t k = k0; k <= k1; ++k) {
        const real part = parts[k - k0];
        slope[k] += part * sv;
        intercept[k] += part * bv;
        volume[k] += part;
      }
    }
  } else {
    real lo = cut(zk[k0] - zeta);
    for (std::size_t k = k0; k <= k1; ++k) {
      const real hi = cut(zk[k + 1] - zeta);
      const real part = hi - lo;
      lo = hi;
      slope[k] += part * sv;
      intercept[k] += part * bv;
      volume[k] += part;
      if (applied) applied[k] += part * fv;
    }
  }
  return {fx, ds.force.z + buoyancy};
}

Wind::Deep Wind::deep_params() const {
  return {bed_z_.data(), bed_z_.size(), static_cast<real>(bed_z_.size()) / lx_, cfg_.bed_following, z_bottom_,
          drag_, fluid_.rho_f * gravity_};
}

void Wind::apply_forces(Grains& g) {
  const std::size_t n = g.owned();
  const Deep deep = deep_params();
  // Grains [begin, end), their linearised drag binned into the given cell sums.
  // Two passes: every grain's zeta and the forces below the column (deep_forces, vectorised), then
  // the grains in the column, one by one (column_force).
  zeta_.resize(n);
  auto block = [&, deep](std::size_t begin, std::size_t end, real* slope, real* intercept, real* volume,
                         real* applied) {
    const std::uint8_t* fixed = g.fixed.data();
    const real* radius = g.radius.data();
    real *fx = g.fx.data(), *fz = g.fz.data();
    deep_forces(static_cast<std::ptrdiff_t>(begin), static_cast<std::ptrdiff_t>(end), g.x.data(), g.z.data(),
                g.vx.data(), g.vz.data(), radius, g.inv_mass.data(), fx, fz, zeta_.data(), deep.bed_z,
                deep.ncol, deep.inv_bed_dx, deep.bed_following, deep.z_bottom, deep.drag,
                deep.rho_g);
    for (std::size_t i = begin; i < end; ++i) {
      const real zeta = zeta_[i];
      if (fixed[i] || zeta + radius[i] <= deep.z_bottom) continue;  // fixed, or done above
      const Force2 f = column_force(g, i, zeta, slope, intercept, volume, applied);
      fx[i] += f.x;
      fz[i] += f.z;
    }
  };
  const int nt = team_size_for(n);
  if (nt == 1) {
    block(0, n, slope_sum_.data(), intercept_sum_.data(), volume_sum_.data(), applied_sum_.data());
  } else {
    // One block of grains per thread; thread 0 bins into the shared sums, the others into their
    // own bins, added in thread order after the loop (deterministic for a given team).
    const std::size_t cells = slope_sum_.size();
    if (thread_bins_.size() < 4 * cells * static_cast<std::size_t>(nt - 1))
      thread_bins_.assign(4 * cells * static_cast<std::size_t>(nt - 1), 0);
#pragma omp parallel num_threads(nt)
    {
      // (no structured bindings: clang does not let an OpenMP region's nested constructs use them)
      const TeamMember me = team_member();  // the team may be smaller than asked (OMP_DYNAMIC, limits)
      const std::size_t t = me.t, team = me.team;
      real *slope = slope_sum_.data(), *intercept = intercept_sum_.data(), *volume = volume_sum_.data(),
           *applied = applied_sum_.data();
      if (t > 0) {
        slope = thread_bins_.data() + 4 * cells * (t - 1);
        intercept = slope + cells, volume = intercept + cells, applied = volume + cells;
        std::fill(slope, slope + 4 * cells, real(0));
      }
      const GrainBlock own = grain_block(n, t, team);
      const std::size_t begin = own.begin, end = own.end;
      block(begin, end, slope, intercept, volume, applied);
#pragma omp barrier
#pragma omp master
      for (std::size_t u = 1; u < team; ++u) {
        const real* b = thread_bins_.data() + 4 * cells * (u - 1);
        for (std::size_t k = 0; k < cells; ++k) {
          slope_sum_[k] += b[k];
          intercept_sum_[k] += b[cells + k];
          volume_sum_[k] += b[2 * cells + k];
          applied_sum_[k] += b[3 * cells + k];
        }
      }
    }
  }
  ++steps_since_solve_;
  ++applied_steps_;
}

void Wind::sample_all(const Grains& g, real w) {
  const Deep deep = deep_params();
  for (std::size_t i = 0; i < g.owned(); ++i) {
    if (g.fixed[i]) continue;
    const real zeta = deep.zeta(g.x[i], g.z[i]);
    if (zeta + g.radius[i] > deep.z_bottom)  // the grains below the column bin nothing
      column_force(g, i, zeta, slope_sum_.data(), intercept_sum_.data(), volume_sum_.data(), nullptr);
  }
  steps_since_solve_ = 1;
  fold(w);
}

// Folds the mean per step since the last solve into the running averages, with weight w.
void Wind::fold(real w) {
  if (rank_sum_) {  // the three bins summed over the ranks in one call
    const auto bins = {&slope_sum_, &intercept_sum_, &volume_sum_};
    rank_buffer_.clear();
    for (const auto* v : bins) rank_buffer_.insert(rank_buffer_.end(), v->begin(), v->end());
    rank_sum_(rank_buffer_);
    auto at = rank_buffer_.cbegin();
    for (auto* v : bins) {
      std::copy_n(at, v->size(), v->begin());
      at += static_cast<std::ptrdiff_t>(v->size());
    }
  }
  const real inv_steps = 1 / static_cast<real>(std::max<std::uint64_t>(steps_since_solve_, 1));
  const real area = lx_ * kBoxThickness;
  top_cell_ = 0;
  for (std::size_t k = 0; k + 1 < z_.size(); ++k) {
    const real phi = volume_sum_[k] * inv_steps / (area * (z_[k + 1] - z_[k]));
    slope_avg_[k] += w * (slope_sum_[k] * inv_steps - slope_avg_[k]);
    intercept_avg_[k] += w * (intercept_sum_[k] * inv_steps - intercept_avg_[k]);
    phi_avg_[k] += w * (std::min<real>(phi, real(0.95)) - phi_avg_[k]);
    slope_sum_[k] = intercept_sum_[k] = volume_sum_[k] = 0;
    if (phi_avg_[k] > 0) top_cell_ = k + 1;
  }
  steps_since_solve_ = 0;
}

void Wind::measure_bed(const Grains& g, bool first) {
  if (!cfg_.bed_following) return;  // Z stays 0
  std::fill(column_volume_.begin(), column_volume_.end(), 0);
  const std::size_t ncol = column_volume_.size();
  const real inv_dx = static_cast<real>(ncol) / lx_;
  for (std::size_t i = 0; i < g.owned(); ++i) {
    const real dia = 2 * g.radius[i];
    auto c = static_cast<std::size_t>(g.x[i] * inv_dx);
    if (c >= ncol) c = ncol - 1;
    column_volume_[c] += grain_volume(dia);
  }
  if (rank_sum_) rank_sum_(column_volume_);
  ripples::bed_elevation(column_volume_.data(), ncol, lx_, phi_b_, bed_now_.data());
  const real w = first ? 1 : weight_;
  for (std::size_t c = 0; c < ncol; ++c) bed_z_[c] += w * (bed_now_[c] - bed_z_[c]);
}

void Wind::end_step(const Grains& g, real t) {
  if (steps_since_solve_ < cfg_.solve_every) return;
  fold(weight_);
  measure_bed(g, false);
  u_star_now_ = u_star_at(t);
  solve();
}

void Wind::solve() {
  const std::size_t n = z_.size();
  const ColumnDrag drag{slope_avg_.data(), intercept_avg_.data(), phi_avg_.data(), lx_ * kBoxThickness};
  const real guess = solves_ > 0 ? tau_f_[0] : fluid_.rho_f * u_star_now_ * u_star_now_;
  const int shots = solve_coupled_column(fluid_, u_star_now_, drag, z_.data(), n, top_cell_ + 1, u_.data(),
                                         l_.data(), tau_f_.data(), guess);
  if (shots < 0)
    throw std::runtime_error(fmt::format(
        "wind: the fluid column did not converge (solve {}, u_* = {} sqrt(g d), {} shots); the grains' "
        "drag may be non-finite (a numerical fault upstream) or the grid too coarse",
        solves_ + 1, u_star_now_, -shots));
  shots_ += static_cast<std::uint64_t>(shots);
  // tau_p = rho_f u_*^2 - tau_f: the force on the grains above, drag and Archimedes, per area.
  const real tau0 = fluid_.rho_f * u_star_now_ * u_star_now_;
  for (std::size_t k = 0; k < n; ++k) tau_p_[k] = tau0 - tau_f_[k];
  // d tau_f / dz per cell, for the horizontal Archimedes force.
  for (std::size_t k = 0; k + 1 < n; ++k) dtau_f_[k] = (tau_f_[k + 1] - tau_f_[k]) / (z_[k + 1] - z_[k]);
  dtau_f_[n - 1] = 0;
  update_cell_fluid();
  ++solves_;
}

}  // namespace ripples
