#include "ripples/dem/integrator.hpp"

#include <cmath>

#include "ripples/core/box.hpp"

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

}  // namespace ripples
