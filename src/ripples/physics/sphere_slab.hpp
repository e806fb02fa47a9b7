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

}  // namespace ripples
