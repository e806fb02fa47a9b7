// The periodic direction x of the box.
#pragma once

#include "ripples/core/real.hpp"

namespace ripples {

// Minimum-image separation along x for a box of length lx, assuming |dx| < 1.5 lx.
RIPPLES_HD inline real min_image(real dx, real lx) {
  if (dx > real(0.5) * lx) return dx - lx;
  if (dx < real(-0.5) * lx) return dx + lx;
  return dx;
}

// Wraps x into [0, lx), assuming -lx <= x < 2 lx. (x + lx can round to lx for a tiny negative x:
// that is mapped to 0.)
RIPPLES_HD inline real wrap(real x, real lx) {
  if (x >= lx) x -= lx;
  else if (x < 0) x += lx;
  return x < lx ? x : real(0);
}

}  // namespace ripples
