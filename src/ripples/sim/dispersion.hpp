// The dispersion relation of the ripple instability (paper Eq. 3, Fig. 3): growth rates sigma(k)
// measured on sinusoidal beds, fitted by sigma = a phi_b k - b q_s k^2, i.e. the straight line
// sigma / k = a phi_b - b q_s k, weighted by the errors of sigma / k. phi_b is the
// erosion/deposition rate and q_s the flux of the same wind (measured on those runs). The most
// unstable wavenumber is k* = a phi_b / (2 b q_s), lambda* = 2 pi / k*, with errors from the fit's
// covariance (delta method).
#pragma once

#include <span>
#include <string>
#include <vector>

#include "ripples/analysis/statistics.hpp"
#include "ripples/core/real.hpp"

namespace ripples {

struct GrowthPoint {
  real k = 0;                        // [1/d]
  real sigma = 0, sigma_error = 0;   // [sqrt(g/d)]
  std::size_t realisations = 1;      // runs (beds) behind sigma
};

// One growth rate per wavenumber from several realisations (runs from different beds) of each:
// the mean of their sigma, with the larger of two errors: the realisations' scatter (sample
// standard deviation / sqrt(n)) and the runs' own errors (their rms / sqrt(n)). With n = 1 the
// run's own error. The scatter of a few realisations is itself uncertain (n = 2: one degree of
// freedom), which is why the runs' errors bound it from below.
std::vector<GrowthPoint> combine_realisations(std::span<const GrowthPoint> runs);

struct DispersionFit {
  MeanError a, b;                    // dimensionless prefactors
  MeanError k_max, lambda_max;       // most unstable wavenumber [1/d] and wavelength [d]
  // sigma has a maximum at k > 0 only when a phi_b > 0 (long waves grow) and b q_s > 0 (short
  // ones decay); otherwise k_max and lambda_max are the formula's values, which mean nothing.
  bool has_maximum = false;
  real chi2 = 0;
  std::size_t dof = 0;
  // sqrt(chi2 / dof) when above 1, else 1: each growth rate's error is its own run's fit's, and a
  // chi2 well above its dof says the points scatter more than that (runs from different beds
  // differ by more than one run's error); the errors times this allow for it.
  real error_scale = 1;
};

// erosion_rate (phi_b) and q_s with their errors, which add to the errors of a and b.
DispersionFit fit_dispersion(std::span<const GrowthPoint> points, MeanError erosion_rate, MeanError q_s);

// speeds (optional, one per point, same order; GrowthPoint's sigma fields holding c and its
// error): each mode's propagation speed from its phase drift, written beside its growth rate.
std::string dispersion_toml(const DispersionFit& fit, std::span<const GrowthPoint> points, MeanError erosion_rate,
                            MeanError q_s, std::span<const GrowthPoint> speeds = {});

}  // namespace ripples
