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
  const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(g.size());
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
    vx[i] += half_dt * fx[i] * im[i];
    vz[i] += half_dt * fz[i] * im[i];
    w[i] += half_dt * tq[i] * ii[i];
  }
}

void drift(Grains& g, real dt, real lx, real height) {
  const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(g.size());
  real* __restrict x = g.x.data();
  real* __restrict z = g.z.data();
  real* __restrict vz = g.vz.data();
  const real* __restrict vx = g.vx.data();
  const real* __restrict r = g.radius.data();
#pragma omp parallel for schedule(static) if (n >= kParallelMinGrains)
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    x[i] = wrap(x[i] + dt * vx[i], lx);
    real zi = z[i] + dt * vz[i];
    const real top = height - r[i];
    if (zi > top) {  // frictionless reflecting wall: mirror the position and the normal velocity
      zi = 2 * top - zi;
      vz[i] = -std::fabs(vz[i]);
    }
    z[i] = zi;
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
// (every array a parameter of its own, for __restrict).
RIPPLES_CLONES
RangeResult first_half_range(std::ptrdiff_t begin, std::ptrdiff_t end, real half_dt, real dt, real lx, real height,
                             real gravity, const real* __restrict limit2, const ContactParams c, real* __restrict x,
                             real* __restrict z, real* __restrict vx, real* __restrict vz, real* __restrict w,
                             real* __restrict fx, real* __restrict fz, real* __restrict tq,
                             const real* __restrict im, const real* __restrict ii, const real* __restrict r,
                             real* __restrict spring, const real* __restrict rx, const real* __restrict rz) {
  int moved = 0;
  std::size_t contacts = 0;
  std::int64_t max_bits = 0;
  for (std::ptrdiff_t i = begin; i < end; ++i) {
    // kick
    const real vxi = vx[i] + half_dt * fx[i] * im[i];
    real vzi = vz[i] + half_dt * fz[i] * im[i];
    const real wi = w[i] + half_dt * tq[i] * ii[i];
    // drift: wrap (box.hpp's wrap, as selects) and the frictionless reflecting top wall
    const real xi = wrap(x[i] + dt * vxi, lx);
    real zi = z[i] + dt * vzi;
    const real ri = r[i];
    const real top = height - ri;
    const bool above = zi > top;
    zi = above ? 2 * top - zi : zi;
    vzi = above ? -std::fabs(vzi) : vzi;
    // the neighbour list's validity (box.hpp's min_image)
    const real dx = min_image(xi - rx[i], lx);
    const real dz = zi - rz[i];
    moved |= static_cast<int>(dx * dx + dz * dz > limit2[i]);
    // the loads: gravity, then the floor (contacts.hpp's floor_contact, as selects; free: im > 0)
    const real overlap = ri - zi;
    const bool touch = overlap > 0 && im[i] > 0;
    const RelativeVelocity rv = relative_velocity(0, 1, vxi, vzi, ri, wi, 0, 0);
    const ContactForce f = contact_force(c, overlap, rv.vn, rv.vt, spring[i], dt);
    spring[i] = touch ? f.xi : real(0);
    const real weight = im[i] > 0 ? -gravity / im[i] : real(0);
    fx[i] = touch ? real(0) - f.ft : real(0);
    fz[i] = touch ? weight + f.fn : weight;
    tq[i] = touch ? real(0) + ri * f.ft : real(0);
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

}  // namespace

FirstHalfResult first_half_step(Grains& g, const FirstHalfParams& p, std::vector<real>& wall_history,
                                std::span<const real> x0, std::span<const real> z0, std::span<const real> limit2) {
  const std::size_t n = g.size();
  const bool built = x0.size() == n && z0.size() == n && limit2.size() == n;
  // Without a list (never built) moved is set below; the kernel then reads any array it does not
  // write (its __restrict pointers must not alias one it writes).
  const real* rx = built ? x0.data() : g.radius.data();
  const real* rz = built ? z0.data() : g.radius.data();
  const real* lim = built ? limit2.data() : g.radius.data();
  auto range = [&](std::size_t begin, std::size_t end) {
    return first_half_range(static_cast<std::ptrdiff_t>(begin), static_cast<std::ptrdiff_t>(end), p.half_dt, p.dt,
                            p.lx, p.height, p.gravity, lim, p.contact, g.x.data(), g.z.data(), g.vx.data(),
                            g.vz.data(), g.omega.data(), g.fx.data(), g.fz.data(), g.torque.data(),
                            g.inv_mass.data(), g.inv_inertia.data(), g.radius.data(), wall_history.data(), rx, rz);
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
