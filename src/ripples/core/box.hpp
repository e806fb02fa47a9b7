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

// Wraps x into [0, lx), assuming -lx <= x < 2 lx.
RIPPLES_HD inline real wrap(real x, real lx) {
  if (x >= lx) return x - lx;
  if (x < 0) return x + lx;
  return x;
}

}  // namespace ripples
