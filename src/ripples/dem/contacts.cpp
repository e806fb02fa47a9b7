#include "ripples/dem/contacts.hpp"

#include <algorithm>
#include <cmath>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "ripples/core/box.hpp"

namespace ripples {

namespace {

// Contacts of grains [begin, end) with their partners; loads of i go to (fxo, fzo, tqo) through
// the j side as well. Returns this block's stats.
ContactStats pair_block(std::size_t begin, std::size_t end, const Grains& g, const NeighborList& nl,
                        real* __restrict hist, const ContactParams& p, real lx, real dt,
                        real* __restrict fx, real* __restrict fz, real* __restrict tq,
                        std::vector<real>* collisions, real collision_speed) {
  ContactStats st;
  const std::uint32_t* __restrict start = nl.start().data();
  const std::uint32_t* __restrict partner = nl.partner().data();
  const real* __restrict x = g.x.data();
  const real* __restrict z = g.z.data();
  const real* __restrict vx = g.vx.data();
  const real* __restrict vz = g.vz.data();
  const real* __restrict w = g.omega.data();
  const real* __restrict r = g.radius.data();
  for (std::size_t i = begin; i < end; ++i) {
    const real xi = x[i], zi = z[i], ri = r[i], vxi = vx[i], vzi = vz[i], wi = w[i];
    real fxi = 0, fzi = 0, tqi = 0;
    for (std::uint32_t k = start[i]; k < start[i + 1]; ++k) {
      const std::uint32_t j = partner[k];
      const real dx = min_image(xi - x[j], lx);
      const real dz = zi - z[j];
      const real rsum = ri + r[j];
      const real d2 = dx * dx + dz * dz;
      if (d2 >= rsum * rsum) {
        hist[k] = 0;
        continue;
      }
      const real dist = std::sqrt(d2);
      const PairGeometry geo = pair_geometry(dx, dz, dist, ri, r[j]);
      const RelativeVelocity rv =
          relative_velocity(geo.nx, geo.nz, vxi - vx[j], vzi - vz[j], ri, wi, r[j], w[j]);
      // A contact that begins: its spring is zero (set when the pair was last apart).
      if (collisions && hist[k] == 0 && -rv.vn > collision_speed)
        collisions->push_back(z[j] + dz * (r[j] / rsum));
      const ContactForce f = contact_force(p, geo.overlap, rv.vn, rv.vt, hist[k], dt);
      hist[k] = f.xi;
      // F on i = fn n + ft t with t = (-n_z, n_x); -F on j. Both torques are r ft (see header).
      const real fxk = f.fn * geo.nx - f.ft * geo.nz;
      const real fzk = f.fn * geo.nz + f.ft * geo.nx;
      fxi += fxk;
      fzi += fzk;
      tqi += ri * f.ft;
      fx[j] -= fxk;
      fz[j] -= fzk;
      tq[j] += r[j] * f.ft;
      ++st.contacts;
      st.max_overlap = std::fmax(st.max_overlap, geo.overlap);
    }
    fx[i] += fxi;
    fz[i] += fzi;
    tq[i] += tqi;
  }
  return st;
}

// Threads available to a new team here: 1 inside a parallel region (no nesting).
int thread_count() {
#ifdef _OPENMP
  return omp_in_parallel() ? 1 : omp_get_max_threads();
#else
  return 1;
#endif
}

}  // namespace

void ContactWorkspace::resize(std::size_t threads, std::size_t n) {
  if (collisions.size() < threads) collisions.resize(threads);
  const std::size_t size = threads > 1 ? (threads - 1) * n : 0;
  if (fx.size() != size) {
    fx.assign(size, 0);
    fz.assign(size, 0);
    torque.assign(size, 0);
  }
}

ContactStats compute_pair_contacts(Grains& g, const NeighborList& nl, std::vector<real>& history,
                                   const ContactParams& p, real lx, real dt, ContactWorkspace& ws) {
  const std::size_t n = g.size();
  const int nt = thread_count();
  const bool log = ws.collision_speed >= 0;
  if (nt == 1 || static_cast<long>(n) < kParallelMinGrains) {
    if (log && ws.collisions.empty()) ws.collisions.resize(1);
    return pair_block(0, n, g, nl, history.data(), p, lx, dt, g.fx.data(), g.fz.data(), g.torque.data(),
                      log ? &ws.collisions[0] : nullptr, ws.collision_speed);
  }
  ws.resize(static_cast<std::size_t>(nt), n);
  std::size_t contacts = 0;
  real max_overlap = 0;
#pragma omp parallel num_threads(nt) reduction(+ : contacts) reduction(max : max_overlap)
  {
#ifdef _OPENMP
    const int t = omp_get_thread_num();
    const int team = omp_get_num_threads();  // may be fewer than asked (OMP_DYNAMIC, limits)
#else
    const int t = 0, team = 1;
#endif
    // Partition and reduce over the team actually running, so no grain is left out and no
    // buffer of an absent thread is summed.
    const std::size_t begin = n * static_cast<std::size_t>(t) / team,
                      end = n * (static_cast<std::size_t>(t) + 1) / team;
    real* bx = g.fx.data();
    real* bz = g.fz.data();
    real* bt = g.torque.data();
    if (t > 0) {
      const std::size_t off = (static_cast<std::size_t>(t) - 1) * n;
      bx = ws.fx.data() + off;
      bz = ws.fz.data() + off;
      bt = ws.torque.data() + off;
      std::fill(bx, bx + n, real(0));
      std::fill(bz, bz + n, real(0));
      std::fill(bt, bt + n, real(0));
    }
#pragma omp barrier
    const ContactStats st = pair_block(begin, end, g, nl, history.data(), p, lx, dt, bx, bz, bt,
                                       log ? &ws.collisions[static_cast<std::size_t>(t)] : nullptr,
                                       ws.collision_speed);
    contacts += st.contacts;
    max_overlap = std::fmax(max_overlap, st.max_overlap);
#pragma omp barrier
#pragma omp for schedule(static)
    for (std::size_t i = 0; i < n; ++i) {
      for (int u = 1; u < team; ++u) {
        const std::size_t off = (static_cast<std::size_t>(u) - 1) * n + i;
        g.fx[i] += ws.fx[off];
        g.fz[i] += ws.fz[off];
        g.torque[i] += ws.torque[off];
      }
    }
  }
  return {contacts, max_overlap};
}

ContactStats compute_floor_contacts(Grains& g, std::vector<real>& wall_history,
                                    const ContactParams& p, real dt) {
  const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(g.size());
  std::size_t contacts = 0;
  real max_overlap = 0;
#pragma omp parallel for schedule(static) if (n >= kParallelMinGrains) \
    reduction(+ : contacts) reduction(max : max_overlap)
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    const real overlap = g.radius[i] - g.z[i];
    if (overlap <= 0 || g.fixed[i]) {
      wall_history[i] = 0;
      continue;
    }
    // The wall plays the part of j with n = (0, 1), r_j = 0 and no velocity.
    const RelativeVelocity rv = relative_velocity(0, 1, g.vx[i], g.vz[i], g.radius[i], g.omega[i], 0, 0);
    const ContactForce f = contact_force(p, overlap, rv.vn, rv.vt, wall_history[i], dt);
    wall_history[i] = f.xi;
    g.fx[i] -= f.ft;
    g.fz[i] += f.fn;
    g.torque[i] += g.radius[i] * f.ft;
    ++contacts;
    max_overlap = std::fmax(max_overlap, overlap);
  }
  return {contacts, max_overlap};
}

}  // namespace ripples
