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

// Integrated autocorrelation time of a series, in samples: 1 + 2 sum_{l >= 1} rho(l), the sum
// taken over the lags before the autocorrelation (of the series less its mean) first falls below
// zero; beyond that it is noise. 1 for independent samples (never below 1); n / tau independent
// samples. Unlike blocking, it sees correlations lasting a tenth of the series or more; like any
// estimate from one series, it is biased low when the series holds only a few correlation times.
real integrated_correlation_time(std::span<const real> series);

// Start of the steady state by MSER (White, Simulation 69, 323 (1997)): over batch means of
// `batch` consecutive values, the truncation d that minimises the squared standard error of the
// mean of what is left, sum (y_i - mean)^2 / (n - d)^2, searched over the first half of the series.
// Returns the index of the first value of the steady part.
struct SteadyState {
  std::size_t start = 0;  // first index of the steady part
  bool steady = false;    // the minimum lies inside the first half, not at its end
};
SteadyState mser_steady_state(std::span<const real> series, std::size_t batch = 5);

// Drift of a series that should be steady (MSER alone does not see a relaxation that lasts past
// the first half of the series, nor a hump): the series is cut into kDriftBlocks equal blocks and
// their means are put to two tests, each at the 1 % level for independent Gaussian block means:
//  - a trend: the slope of a straight line through the block means against its error from their
//    residual scatter, |t| > Student's two-sided 1 % point for kDriftBlocks - 2 degrees of freedom;
//  - any slow variation (a hump, a trend, an oscillation longer than a block): von Neumann's ratio
//    of the mean squared successive difference to the variance, eta = sum (y_{b+1} - y_b)^2 /
//    sum (y_b - mean)^2, expected 2 for independent means and small when neighbours are alike;
//    eta < its 1 % point.
// Either makes the series `drifting` (a steady series is called drifting ~2 % of the time). The
// tests take the block means as independent: a block must be long against the correlation time,
// so a series should span at least ~50 correlation times (`correlation`, from the blocking error:
// (error / naive error)^2 / 2 samples, reported but not acted on, because a series too short
// for its blocks is also too short to measure its own correlation time). `change` is the fitted
// change over the whole series (slope times its length), `change_error` its error.
struct Drift {
  real change = 0, change_error = 0;
  real t = 0;              // slope / its error
  real eta = 2;            // von Neumann's ratio of the block means
  real correlation = 0;    // integrated correlation time of the series [samples]
  bool drifting = false;
  bool tested = false;     // false: fewer than 2 samples a block, nothing said
};
inline constexpr std::size_t kDriftBlocks = 12;
inline constexpr real kDriftStudentT = 3.169;  // t_{0.995} for 10 degrees of freedom
// The 1 % point of von Neumann's ratio for 12 independent Gaussian values (Monte Carlo, 4e5
// draws: 0.824 +- 0.003; Statistics.DriftTestFalseAlarmRateIsTwoPercent checks the rate).
inline constexpr real kDriftVonNeumann = 0.824;
Drift drift_test(std::span<const real> series);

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
