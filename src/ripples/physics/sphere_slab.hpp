// Volume of the part of a sphere (centre height zc, radius r) between the planes z1 < z2:
// pi [r^2 u - u^3/3] between the cut heights u = z - zc clamped to [-r, r]. Exact; used for
// volume fraction profiles and to spread a grain's forces over the fluid cells it spans.
#pragma once

#include "ripples/core/real.hpp"

namespace ripples {

RIPPLES_HD inline real sphere_slab_volume(real zc, real r, real z1, real z2) {
  real a = z1 - zc, b = z2 - zc;
  a = a < -r ? -r : a;
  b = b > r ? r : b;
  if (b <= a) return 0;
  return real(3.14159265358979323846) * (r * r * (b - a) - (b * b * b - a * a * a) / 3);
}

// The same volumes over many planes at once: V(u) = pi u (r^2 - u^2/3), u = z - zc clamped to
// [-r, r], is the sphere's volume below the plane z less half its volume, so the slab between
// z1 and z2 is V(z2 - zc) - V(z1 - zc) (sphere_slab_volume to round-off). Consecutive slabs share
// their planes: one evaluation per plane. V(r) - V(-r) is the whole volume; at a clamped plane V is
// exactly V(r) or V(-r), so a slab beyond the sphere is exactly 0.
struct SphereCut {
  real r, pi_r2, pi_3;
  RIPPLES_HD explicit SphereCut(real radius)
      : r(radius), pi_r2(real(3.14159265358979323846) * radius * radius), pi_3(real(3.14159265358979323846) / 3) {}
  RIPPLES_HD real operator()(real u) const {
    u = r < u ? r : u;    // min(u, r) and max(u, -r), in the forms that compile to minsd/maxsd
    u = u < -r ? -r : u;
    return inside(u);
  }
  // The same for a plane known to cut the sphere (|u| <= r), without the clamp. V is flat at
  // u = +-r (V' = pi (r^2 - u^2)), so a plane outside by a rounding error eps is off by O(r eps^2).
  RIPPLES_HD real inside(real u) const { return u * (pi_r2 - pi_3 * (u * u)); }
};

}  // namespace ripples
