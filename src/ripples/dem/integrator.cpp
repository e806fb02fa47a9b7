#include "ripples/dem/integrator.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>

#include "ripples/core/box.hpp"
#include "ripples/core/clones.hpp"
#include "ripples/core/threads.hpp"

namespace ripples {

void kick(Grains& g, real half_dt) {
  const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(g.owned());
  real* __restrict vx = g.vx.data();
  real* __restrict vz = g.vz.data();
  real* __restrict w = g.omega.data();
  const real* __restrict fx = g.fx.data();
  const real* __restrict fz = g.fz.data();
  const real* __restrict tq = g.torque.data();
  const real* __restrict im = g.inv_mass.data();
  const real* __restrict ii = g.inv_inertia.data();
#pragma omp parallel for simd schedule(static) if (n >= kParallelMinGrains)
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    vx[i] = kicked(vx[i], fx[i], im[i], half_dt);
    vz[i] = kicked(vz[i], fz[i], im[i], half_dt);
    w[i] = kicked(w[i], tq[i], ii[i], half_dt);
  }
}

void drift(Grains& g, real dt, real lx, real height) {
  const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(g.owned());
  real* __restrict x = g.x.data();
  real* __restrict z = g.z.data();
  real* __restrict vz = g.vz.data();
  const real* __restrict vx = g.vx.data();
  const real* __restrict r = g.radius.data();
#pragma omp parallel for schedule(static) if (n >= kParallelMinGrains)
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    const Drifted d = drifted(x[i], z[i], vx[i], vz[i], r[i], dt, lx, height);
    x[i] = d.x;
    z[i] = d.z;
    vz[i] = d.vz;
  }
}

void reset_forces(Grains& g, real gravity) {
  const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(g.size());
  real* __restrict fx = g.fx.data();
  real* __restrict fz = g.fz.data();
  real* __restrict tq = g.torque.data();
  const real* __restrict im = g.inv_mass.data();
#pragma omp parallel for simd schedule(static) if (n >= kParallelMinGrains)
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    fx[i] = 0;
    fz[i] = im[i] > 0 ? -gravity / im[i] : 0;
    tq[i] = 0;
  }
}

namespace {

struct RangeResult {
  int moved = 0;  // a grain moved farther than sqrt(limit2) from (rx, rz)
  std::size_t contacts = 0;
  real max_overlap = 0;  // the largest floor overlap
};

// Grains [begin, end) of first_half_step: straight-line code with selects, which GCC vectorises
// (every array a parameter of its own, for __restrict). kScaled: the floor's damping from each
// grain's inverse mass (wall_contact; contact.damping = "restitution"). The body is inlined (flatten)
// into two functions cloned for AVX-512 and AVX2 (core/clones.hpp), one for each.
#define RIPPLES_FIRST_HALF_PARAMS                                                                                   \
  std::ptrdiff_t begin, std::ptrdiff_t end, real half_dt, real dt, real lx, real height, real gravity,            \
      const real *__restrict limit2, const ContactParams c, real *__restrict x, real *__restrict z,               \
      real *__restrict vx, real *__restrict vz, real *__restrict w, real *__restrict fx, real *__restrict fz,     \
      real *__restrict tq, const real *__restrict im, const real *__restrict ii, const real *__restrict r,        \
      real *__restrict spring, const real *__restrict rx, const real *__restrict rz
#define RIPPLES_FIRST_HALF_ARGS \
  begin, end, half_dt, dt, lx, height, gravity, limit2, c, x, z, vx, vz, w, fx, fz, tq, im, ii, r, spring, rx, rz
template <bool kScaled>
inline RangeResult first_half_body(RIPPLES_FIRST_HALF_PARAMS) {
  int moved = 0;
  std::size_t contacts = 0;
  std::int64_t max_bits = 0;
  for (std::ptrdiff_t i = begin; i < end; ++i) {
    // kick, drift
    const real vxi = kicked(vx[i], fx[i], im[i], half_dt);
    const real wi = kicked(w[i], tq[i], ii[i], half_dt);
    const real ri = r[i];
    const Drifted d = drifted(x[i], z[i], vxi, kicked(vz[i], fz[i], im[i], half_dt), ri, dt, lx, height);
    const real xi = d.x, zi = d.z, vzi = d.vz;
    // the neighbour list's validity (box.hpp's min_image)
    const real dx = min_image(xi - rx[i], lx);
    const real dz = zi - rz[i];
    moved |= static_cast<int>(dx * dx + dz * dz > limit2[i]);
    // the loads: gravity, then the floor (free: im > 0)
    const ContactParams& cw = kScaled ? contact_with_mass(c, pair_mass(im[i], 0)) : c;  // (kScaled: damping_ratio > 0)
    const FloorInteraction f = floor_interaction(cw, zi, ri, im[i] > 0, vxi, vzi, wi, spring[i], dt);
    const bool touch = f.touch;
    const real overlap = f.overlap;
    spring[i] = f.spring;
    const real weight = im[i] > 0 ? -gravity / im[i] : real(0);
    fx[i] = touch ? real(0) + f.fx : real(0);
    fz[i] = touch ? weight + f.fz : weight;
    tq[i] = touch ? real(0) + f.torque : real(0);
    x[i] = xi;
    z[i] = zi;
    vx[i] = vxi;
    vz[i] = vzi;
    w[i] = wi;
    contacts += static_cast<std::size_t>(touch);
    const std::int64_t bits = touch ? std::bit_cast<std::int64_t>(overlap) : 0;
    max_bits = bits > max_bits ? bits : max_bits;
  }
  return {moved, contacts, std::bit_cast<real>(max_bits)};
}

RIPPLES_CLONES __attribute__((flatten)) RangeResult first_half_range(RIPPLES_FIRST_HALF_PARAMS) {
  return first_half_body<false>(RIPPLES_FIRST_HALF_ARGS);
}
RIPPLES_CLONES __attribute__((flatten)) RangeResult first_half_range_scaled(RIPPLES_FIRST_HALF_PARAMS) {
  return first_half_body<true>(RIPPLES_FIRST_HALF_ARGS);
}
#undef RIPPLES_FIRST_HALF_PARAMS
#undef RIPPLES_FIRST_HALF_ARGS

}  // namespace

FirstHalfResult first_half_step(Grains& g, const FirstHalfParams& p, std::vector<real>& wall_history,
                                std::span<const real> x0, std::span<const real> z0, std::span<const real> limit2) {
  const std::size_t local = g.size(), n = g.owned();  // (ghosts: their owners move them)
  const bool built = x0.size() == local && z0.size() == local && limit2.size() == local;
  // Without a list (never built) moved is set below; the kernel then reads any array it does not
  // write (its __restrict pointers must not alias one it writes).
  const real* rx = built ? x0.data() : g.radius.data();
  const real* rz = built ? z0.data() : g.radius.data();
  const real* lim = built ? limit2.data() : g.radius.data();
  const auto kernel = p.contact.damping_ratio > 0 ? first_half_range_scaled : first_half_range;
  auto range = [&](std::size_t begin, std::size_t end) {
    return kernel(static_cast<std::ptrdiff_t>(begin), static_cast<std::ptrdiff_t>(end), p.half_dt, p.dt, p.lx,
                  p.height, p.gravity, lim, p.contact, g.x.data(), g.z.data(), g.vx.data(), g.vz.data(),
                  g.omega.data(), g.fx.data(), g.fz.data(), g.torque.data(), g.inv_mass.data(),
                  g.inv_inertia.data(), g.radius.data(), wall_history.data(), rx, rz);
  };
  RangeResult all;
  const int nt = team_size_for(n);
  if (nt == 1) {
    all = range(0, n);
  } else {
    int moved = 0;
    std::size_t contacts = 0;
    real max_overlap = 0;
#pragma omp parallel num_threads(nt) reduction(| : moved) reduction(+ : contacts) reduction(max : max_overlap)
    {
      // (no structured bindings: clang does not let an OpenMP region's nested constructs use them)
      const TeamMember me = team_member();  // the team may be smaller than asked (OMP_DYNAMIC, limits)
      const std::size_t t = me.t, team = me.team;
      const GrainBlock own = grain_block(n, t, team);
      const std::size_t begin = own.begin, end = own.end;
      const RangeResult mine = range(begin, end);
      moved |= mine.moved;
      contacts += mine.contacts;
      max_overlap = std::max(max_overlap, mine.max_overlap);
    }
    all = {moved, contacts, max_overlap};
  }
  FirstHalfResult result;
  result.moved = !built || all.moved != 0;
  result.floor.contacts = all.contacts;
  result.floor.max_overlap = all.max_overlap;
  return result;
}

}  // namespace ripples
