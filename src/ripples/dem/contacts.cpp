#include "ripples/dem/contacts.hpp"

#include <cmath>

#include "ripples/core/box.hpp"

namespace ripples {

ContactStats compute_pair_contacts(Grains& g, const NeighborList& nl, std::vector<real>& history,
                                   const ContactParams& p, real lx, real dt) {
  ContactStats st;
  const auto& start = nl.start();
  const auto& partner = nl.partner();
  const std::size_t n = g.size();
  real* __restrict fx = g.fx.data();
  real* __restrict fz = g.fz.data();
  real* __restrict tq = g.torque.data();
  const real* __restrict x = g.x.data();
  const real* __restrict z = g.z.data();
  const real* __restrict vx = g.vx.data();
  const real* __restrict vz = g.vz.data();
  const real* __restrict w = g.omega.data();
  const real* __restrict r = g.radius.data();
  real* __restrict hist = history.data();
  for (std::size_t i = 0; i < n; ++i) {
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

ContactStats compute_floor_contacts(Grains& g, std::vector<real>& wall_history,
                                    const ContactParams& p, real dt) {
  ContactStats st;
  const std::size_t n = g.size();
  for (std::size_t i = 0; i < n; ++i) {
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
    ++st.contacts;
    st.max_overlap = std::fmax(st.max_overlap, overlap);
  }
  return st;
}

}  // namespace ripples
