#include "ripples/analysis/bed_analysis.hpp"

#include <fftw3.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

namespace ripples {

namespace {

constexpr real kTwoPi = 2 * std::numbers::pi_v<real>;

// Error of the slope of a least-squares line through serially correlated samples. The profiles
// are sampled faster than their noise decorrelates (Z is a running average over
// wind.averaging_time, and the grains near the surface move on longer times still), so the
// residual-scatter error of fit_line, which takes the samples as independent, is too small by the
// square root of the residuals' integrated correlation time in samples: the slope's variance
// inflation when the correlation time is short against the series. The inflation is the larger
// of two estimates of that time: blocking the residuals (Flyvbjerg & Petersen: (blocked error /
// naive error)^2), which cannot see beyond blocks of n/16 samples, and the autocorrelation summed
// to its first zero (integrated_correlation_time), which can. A run's bed mode decorrelates over
// 50-200 samples of 1000 (docs/ripples.md), where blocking alone gave errors 1.4-2.6 times too
// small. Never below the independent-sample error. Also the number of independent samples,
// n / inflation: with few (under ~20), any error from one series is itself uncertain and, from a
// detrended series, biased low (BedAnalysis.SlopeErrorsOfSlowlyDecorrelatingSamplesAreFlagged).
struct SlopeError {
  real error = 0;
  std::size_t independent = 0;
};
SlopeError correlated_slope_error(std::span<const real> x, std::span<const real> y, const LineFit& f) {
  std::vector<real> r(y.size());
  for (std::size_t i = 0; i < y.size(); ++i) r[i] = y[i] - (f.a + f.b * x[i]);
  const BlockedError be = blocked_mean(r);
  real inflation = integrated_correlation_time(r);
  if (be.naive_error > 0 && std::isfinite(be.value.error))
    inflation = std::fmax(inflation, (be.value.error / be.naive_error) * (be.value.error / be.naive_error));
  inflation = std::fmax(1, inflation);
  const auto independent = static_cast<std::size_t>(std::fmax(1, std::floor(static_cast<real>(y.size()) / inflation)));
  return {std::sqrt(f.var_b * inflation), independent};
}

// Real -> half-complex transform of z (unnormalised), with FFTW's estimate planner.
std::vector<std::complex<real>> r2c(std::span<const real> z) {
  const int n = static_cast<int>(z.size());
  if (n < 2) throw std::invalid_argument("bed analysis: a profile needs at least 2 columns");
  std::vector<double> in(z.begin(), z.end());
  std::vector<std::complex<double>> out(static_cast<std::size_t>(n / 2 + 1));
  fftw_plan plan = fftw_plan_dft_r2c_1d(n, in.data(), reinterpret_cast<fftw_complex*>(out.data()), FFTW_ESTIMATE);
  if (!plan) throw std::runtime_error("bed analysis: FFTW could not plan a transform");
  fftw_execute(plan);
  fftw_destroy_plan(plan);
  return {out.begin(), out.end()};
}

// Inverse of r2c for a half spectrum of a length-n signal (unnormalised).
std::vector<real> c2r(std::vector<std::complex<real>> spec, std::size_t n) {
  std::vector<double> out(n);
  fftw_plan plan = fftw_plan_dft_c2r_1d(static_cast<int>(n), reinterpret_cast<fftw_complex*>(spec.data()),
                                        out.data(), FFTW_ESTIMATE);
  if (!plan) throw std::runtime_error("bed analysis: FFTW could not plan a transform");
  fftw_execute(plan);
  fftw_destroy_plan(plan);
  return {out.begin(), out.end()};
}

// Offset of the peak of the periodic series c near index i: the vertex of the least-squares
// parabola through the 2h + 1 samples around i (h >= 1; a wide window averages the noise of a
// broad peak), kept within the window.
real peak_offset(const std::vector<real>& c, std::size_t i, std::size_t h) {
  const std::size_t n = c.size();
  h = std::max<std::size_t>(1, std::min(h, n / 4));
  // Fit c = a + b s + q s^2 for s = -h..h: the moments of a symmetric grid decouple b from (a, q).
  real s2 = 0, s4 = 0, y0 = 0, y1 = 0, y2 = 0;
  for (long s = -static_cast<long>(h); s <= static_cast<long>(h); ++s) {
    const real y = c[(i + n + static_cast<std::size_t>(s + static_cast<long>(n))) % n];
    const real x = static_cast<real>(s);
    s2 += x * x, s4 += x * x * x * x, y0 += y, y1 += x * y, y2 += x * x * y;
  }
  const real m = static_cast<real>(2 * h + 1);
  const real b = y1 / s2;
  const real q = (m * y2 - s2 * y0) / (m * s4 - s2 * s2);
  if (!(q < 0)) return 0;
  return std::clamp(-b / (2 * q), -static_cast<real>(h), static_cast<real>(h));
}

// The phase of mode m referred to x = 0: the samples are at the column centres (j + 1/2) L / N,
// which adds pi m / N to the transform's phase.
real centre_phase(std::complex<real> c, std::size_t m, std::size_t n) {
  real p = std::arg(c) - std::numbers::pi_v<real> * static_cast<real>(m) / static_cast<real>(n);
  return p - kTwoPi * std::round(p / kTwoPi);
}

// Circular cross-correlation sum_x a(x) b(x + s), for every lag s (in columns); with a band, of
// the profiles' modes lo..hi only.
std::vector<real> cross_correlation(std::span<const real> a, std::span<const real> b, std::size_t lo = 0,
                                    std::size_t hi = static_cast<std::size_t>(-1)) {
  std::vector<std::complex<real>> fa = r2c(a), fb = r2c(b);
  for (std::size_t k = 0; k < fa.size(); ++k) fa[k] = k >= lo && k <= hi ? std::conj(fa[k]) * fb[k] : 0;
  std::vector<real> c = c2r(fa, a.size());
  for (auto& v : c) v /= static_cast<real>(a.size());
  return c;
}

// One past the last mode the searches consider for a profile of n columns whose half spectrum has
// `modes` entries: Nyquist (m = n/2 of an even n) is left out.
std::size_t mode_end(std::size_t modes, std::size_t n) { return n % 2 == 0 ? modes - 1 : modes; }

// The m in 1 .. N/2 - 1 (neither the mean nor Nyquist) of the largest size(m) for a profile of n
// columns, whose half spectrum has `modes` entries.
template <class Size>
std::size_t largest_mode(std::size_t modes, std::size_t n, Size size) {
  const std::size_t top = mode_end(modes, n);
  if (top < 2) throw std::invalid_argument("bed analysis: a profile needs at least 3 columns");
  std::size_t best = 1;
  for (std::size_t m = 2; m < top; ++m)
    if (size(m) > size(best)) best = m;
  return best;
}

}  // namespace

std::vector<std::complex<real>> fourier_modes(std::span<const real> z) {
  std::vector<std::complex<real>> f = r2c(z);
  const real n = static_cast<real>(z.size());
  for (auto& v : f) v /= n;
  return f;
}

Mode mode(std::span<const real> z, real length, std::size_t m) {
  const std::vector<std::complex<real>> f = fourier_modes(z);
  if (m == 0 || m >= f.size()) throw std::invalid_argument("bed analysis: mode number out of range");
  return {m, length / static_cast<real>(m), 2 * std::abs(f[m]), centre_phase(f[m], m, z.size())};
}

Mode dominant_mode(std::span<const real> z, real length) {
  const std::vector<std::complex<real>> f = fourier_modes(z);
  const std::size_t best = largest_mode(f.size(), z.size(), [&](std::size_t m) { return std::abs(f[m]); });
  return {best, length / static_cast<real>(best), 2 * std::abs(f[best]), centre_phase(f[best], best, z.size())};
}

std::vector<real> change_power(std::span<const real> z0, std::span<const std::vector<real>> rows) {
  if (rows.empty()) throw std::invalid_argument("emerged_mode: no profiles");
  const std::size_t n = z0.size();
  std::vector<real> power(n / 2 + 1, 0), d(n);
  for (const std::vector<real>& r : rows) {
    if (r.size() != n) throw std::invalid_argument("emerged_mode: profiles of different sizes");
    for (std::size_t j = 0; j < n; ++j) d[j] = r[j] - z0[j];
    const std::vector<std::complex<real>> f = fourier_modes(d);
    for (std::size_t m = 0; m < f.size(); ++m) power[m] += std::norm(f[m]) / static_cast<real>(rows.size());
  }
  return power;
}

namespace {

// The emerged mode of a change spectrum `power` (change_power of z0 and rows), its phase that of
// the last row's change.
Mode emerged_of(std::span<const real> power, std::span<const real> z0, std::span<const std::vector<real>> rows,
                real length) {
  const std::size_t n = z0.size();
  const std::size_t best = largest_mode(power.size(), n, [&](std::size_t m) { return power[m]; });
  std::vector<real> d(n);
  for (std::size_t j = 0; j < n; ++j) d[j] = rows.back()[j] - z0[j];
  const std::complex<real> last = fourier_modes(d)[best];
  return {best, length / static_cast<real>(best), 2 * std::sqrt(power[best]), centre_phase(last, best, n)};
}

}  // namespace

Mode emerged_mode(std::span<const real> z0, std::span<const std::vector<real>> rows, real length) {
  return emerged_of(change_power(z0, rows), z0, rows, length);
}

Emergence emergence(std::span<const real> z0, std::span<const std::vector<real>> rows, real length) {
  const std::vector<real> power = change_power(z0, rows);
  const Mode m = emerged_of(power, z0, rows, length);
  return {m, mode_significance(power, m.m, z0.size())};
}

ModeSignificance mode_significance(std::span<const real> power, std::size_t m, std::size_t columns) {
  if (power.size() != columns / 2 + 1) throw std::invalid_argument("mode_significance: power must hold N/2 + 1 modes");
  const std::size_t top = mode_end(power.size(), columns);  // as largest_mode
  if (m == 0 || m >= top) throw std::invalid_argument("mode_significance: mode number out of range");
  ModeSignificance s;
  s.trials = top - 1;
  real sum = 0;
  for (std::size_t j = std::max<std::size_t>(1, (m + 1) / 2); j <= std::min(top - 1, 2 * m); ++j) {
    if (j + 1 >= m && j <= m + 1) continue;
    sum += power[j];
    ++s.band;
  }
  if (s.band < 4 || sum <= 0) {
    s.ratio = s.false_alarm = std::numeric_limits<real>::quiet_NaN();
    return s;
  }
  const real b = static_cast<real>(s.band);
  s.ratio = power[m] / (sum / b);
  // one mode: (1 + r/B)^-B; the largest of `trials`: 1 - (1 - p)^trials, in a form exact for small p
  const real p = std::exp(-b * std::log1p(s.ratio / b));
  s.false_alarm = -std::expm1(static_cast<real>(s.trials) * std::log1p(-p));
  return s;
}

real autocorrelation_wavelength(std::span<const real> z, real length) {
  const std::size_t n = z.size();
  real mean = 0;
  for (real v : z) mean += v / static_cast<real>(n);
  std::vector<real> d(n);
  for (std::size_t i = 0; i < n; ++i) d[i] = z[i] - mean;
  const std::vector<real> c = cross_correlation(d, d);
  // The first positive lobe after the first zero crossing (a periodic profile has equal maxima at
  // every multiple of its wavelength: the first one is the wavelength).
  std::size_t s = 1;
  while (s < n / 2 && c[s] > 0) ++s;
  while (s < n / 2 && c[s] <= 0) ++s;
  if (s >= n / 2) return 0;
  // Noise makes small lobes where C crosses zero: the lobe must reach half the largest
  // correlation beyond the crossing.
  real top = 0;
  for (std::size_t j = s; j <= n / 2; ++j) top = std::max(top, c[j]);
  for (; s <= n / 2; ++s) {
    if (c[s] <= 0) continue;
    std::size_t best = s, j = s;
    for (; j <= n / 2 && c[j] > 0; ++j)
      if (c[j] > c[best]) best = j;
    // The parabola spans a quarter of the lobe (the lobe is half a wavelength wide).
    if (c[best] >= real(0.5) * top)
      return (static_cast<real>(best) + peak_offset(c, best, (j - s) / 4)) * length / static_cast<real>(n);
    s = j;
  }
  return 0;
}

real rms_amplitude(std::span<const real> z) {
  real mean = 0, ss = 0;
  for (real v : z) mean += v / static_cast<real>(z.size());
  for (real v : z) ss += (v - mean) * (v - mean);
  return std::sqrt(2 * ss / static_cast<real>(z.size()));
}

MeanError phase_speed(std::span<const real> t, std::span<const real> phase, real k) {
  if (t.size() != phase.size() || t.size() < 3) throw std::invalid_argument("phase_speed: needs >= 3 phases");
  std::vector<real> u(phase.begin(), phase.end());
  for (std::size_t i = 1; i < u.size(); ++i) {
    real d = u[i] - u[i - 1];
    d -= kTwoPi * std::round(d / kTwoPi);
    u[i] = u[i - 1] + d;
  }
  const LineFit f = fit_line(t, u);
  const SlopeError e = correlated_slope_error(t, u, f);
  return {-f.b / k, e.error / std::fabs(k), e.independent};
}

real profile_shift(std::span<const real> a, std::span<const real> b, real length) {
  if (a.size() != b.size()) throw std::invalid_argument("profile_shift: profiles of different sizes");
  const std::size_t n = a.size();
  // Of the band of modes m/2 .. 2m around the dominant mode m of a: the roughness of the bed that
  // stays put between two profiles correlates at zero lag and pulls the shift towards zero (by
  // ~20 % for noise half the amplitude, persisting over 10 samples, at 0.2 column a sample;
  // BedAnalysis.SpaceTimeSpeedErrorMatchesTheScatter), and most of it lies outside the pattern's band.
  const std::size_t m = dominant_mode(a, length).m;
  const std::vector<real> c = cross_correlation(a, b, std::max<std::size_t>(1, m / 2), 2 * m);
  // A periodic pattern correlates equally at every multiple of its wavelength: the shift is the
  // lag nearest zero, within half the dominant wavelength of a either way.
  const std::size_t reach = std::max<std::size_t>(1, n / (2 * m));
  std::size_t best = 0;
  for (std::size_t j = 1; j < reach; ++j) {
    if (c[j] > c[best]) best = j;
    if (c[n - j] > c[best]) best = n - j;
  }
  // The band-limited correlation is smooth: a parabola through the three samples around the
  // maximum has a bias of -(k dx)^2 / 12 of the shift (~3e-4 for 100 columns a wavelength), where
  // one fitted over a quarter of the reach (as before 2026-12-15) had -2 %.
  real lag = static_cast<real>(best) + peak_offset(c, best, 1);
  if (lag > static_cast<real>(n) / 2) lag -= static_cast<real>(n);
  return lag * length / static_cast<real>(n);
}

MeanError spacetime_speed(std::span<const real> t, std::span<const std::vector<real>> rows, real length) {
  if (t.size() != rows.size() || t.size() < 3) throw std::invalid_argument("spacetime_speed: needs >= 3 profiles");
  std::vector<real> x(t.size(), 0);
  for (std::size_t i = 1; i < rows.size(); ++i) x[i] = x[i - 1] + profile_shift(rows[i - 1], rows[i], length);
  // The cumulative shift is partly a random walk (each shift's error is its own, not only the
  // difference of two profiles' errors), whose residuals about a straight line are correlated
  // over the whole record: no fit of it gives an honest error. The record is cut into
  // kSpeedSegments consecutive segments instead; each gives the speed (shift over duration), and
  // the speed is their mean with its standard error. The segments share their end profiles, whose
  // own errors cancel in the mean but not in the spread: the error is conservative, by up to
  // sqrt(10) when each profile's error is its own (BedAnalysis.SpaceTimeSpeedErrorMatchesTheScatter).
  constexpr std::size_t kSpeedSegments = 10;
  const std::size_t segments = std::min(kSpeedSegments, t.size() - 1);
  std::vector<real> speeds;
  for (std::size_t k = 0; k < segments; ++k) {
    const std::size_t i0 = k * (t.size() - 1) / segments, i1 = (k + 1) * (t.size() - 1) / segments;
    if (!(t[i1] > t[i0])) throw std::invalid_argument("spacetime_speed: times must increase");
    speeds.push_back((x[i1] - x[i0]) / (t[i1] - t[i0]));
  }
  const MeanError v = mean_with_error(speeds);
  return {v.mean, v.error, t.size()};
}

MeanError growth_rate(std::span<const real> t, std::span<const real> amplitude) {
  if (t.size() != amplitude.size() || t.size() < 3) throw std::invalid_argument("growth_rate: needs >= 3 amplitudes");
  std::vector<real> y(amplitude.size());
  for (std::size_t i = 0; i < y.size(); ++i) {
    if (!(amplitude[i] > 0)) throw std::invalid_argument("growth_rate: amplitudes must be > 0");
    y[i] = std::log(amplitude[i]);
  }
  const LineFit f = fit_line(t, y);
  const SlopeError e = correlated_slope_error(t, y, f);
  return {f.b, e.error, e.independent};
}

RoughnessFloor roughness_floor(std::span<const real> z_start, std::span<const real> z_end, std::size_t m,
                               real amplitude, real duration, real length) {
  if (z_start.size() != z_end.size()) throw std::invalid_argument("roughness_floor: profiles of different sizes");
  const std::vector<std::complex<real>> a = fourier_modes(z_start), b = fourier_modes(z_end);
  const std::size_t top = mode_end(a.size(), z_start.size());
  real sum = 0;
  int near = 0;
  for (std::size_t j : {m - 1, m + 1}) {
    if (m == 0 || j < 1 || j >= top) continue;
    sum += 4 * std::norm(b[j] - a[j]);
    ++near;
  }
  const real nan = std::numeric_limits<real>::quiet_NaN();
  if (near == 0 || !(amplitude > 0) || !(duration > 0)) return {nan, nan};
  const real delta = std::sqrt(sum / near);
  const real s = std::sqrt(real(3) / 5) * delta / (amplitude * duration);
  return {s, s * length / (kTwoPi * static_cast<real>(m))};
}

}  // namespace ripples
