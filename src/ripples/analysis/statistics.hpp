// Statistics of time series: steady state detection, means with error bars, straight-line fits.
// Pure functions on spans, no state (docs/transport.md says how a run uses them).
#pragma once

#include <cstddef>
#include <span>

#include "ripples/core/real.hpp"

namespace ripples {

struct MeanError {
  real mean = 0;
  real error = 0;     // standard error of the mean
  std::size_t n = 0;  // values (or blocks) it was made of
};

// Mean of values taken as independent (block means) and its standard error sd / sqrt(n).
// n < 2: error is infinite (one block says nothing about the spread).
MeanError mean_with_error(std::span<const real> values);

// Standard error of the mean of a correlated series by repeated blocking (Flyvbjerg & Petersen,
// J. Chem. Phys. 91, 461 (1989)): the series is halved into pair means level after level, and the
// error is the largest of the blocked estimates over the levels that keep at least min_blocks
// blocks (the plateau for a series much longer than its correlation time; an underestimate
// otherwise, which `blocks` lets a caller see).
struct BlockedError {
  MeanError value;
  std::size_t blocks = 0;  // blocks at the level that gave the error
  real naive_error = 0;    // sd / sqrt(n) of the raw series, for comparison
};
BlockedError blocked_mean(std::span<const real> series, std::size_t min_blocks = 16);

// Start of the steady state by MSER (White, Simulation 69, 323 (1997)): over batch means of
// `batch` consecutive values, the truncation d that minimises the squared standard error of the
// mean of what is left, sum (y_i - mean)^2 / (n - d)^2, searched over the first half of the series.
// Returns the index of the first value of the steady part.
struct SteadyState {
  std::size_t start = 0;  // first index of the steady part
  bool steady = false;    // the minimum lies inside the first half, not at its end
};
SteadyState mser_steady_state(std::span<const real> series, std::size_t batch = 5);

// Least-squares straight line y = a + b x; with sigma (same size), weights 1/sigma^2 and
// parameter errors from the weights; without, errors from the residual scatter.
struct LineFit {
  real a = 0, b = 0;
  real var_a = 0, var_b = 0, cov_ab = 0;
  real chi2 = 0;          // sum of squared (weighted) residuals
  real r2 = 0;            // coefficient of determination (unweighted residuals)
  std::size_t n = 0;
  real x_intercept() const { return -a / b; }  // where the line crosses y = 0
  real x_intercept_error() const;              // by the delta method, with the covariance
};
LineFit fit_line(std::span<const real> x, std::span<const real> y, std::span<const real> sigma = {});

}  // namespace ripples
