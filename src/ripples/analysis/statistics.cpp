#include "ripples/analysis/statistics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

namespace ripples {

MeanError mean_with_error(std::span<const real> values) {
  MeanError r;
  r.n = values.size();
  if (r.n == 0) return {std::numeric_limits<real>::quiet_NaN(), std::numeric_limits<real>::infinity(), 0};
  real sum = 0;
  for (real v : values) sum += v;
  r.mean = sum / static_cast<real>(r.n);
  if (r.n < 2) {
    r.error = std::numeric_limits<real>::infinity();
    return r;
  }
  real ss = 0;
  for (real v : values) ss += (v - r.mean) * (v - r.mean);
  r.error = std::sqrt(ss / static_cast<real>(r.n - 1) / static_cast<real>(r.n));
  return r;
}

BlockedError blocked_mean(std::span<const real> series, std::size_t min_blocks) {
  BlockedError r;
  r.value = mean_with_error(series);
  r.naive_error = r.value.error;
  r.blocks = series.size();
  std::vector<real> level(series.begin(), series.end());
  while (level.size() / 2 >= std::max<std::size_t>(min_blocks, 2)) {
    std::vector<real> next(level.size() / 2);
    for (std::size_t i = 0; i < next.size(); ++i) next[i] = real(0.5) * (level[2 * i] + level[2 * i + 1]);
    level.swap(next);
    const MeanError e = mean_with_error(level);
    if (e.error > r.value.error) {
      r.value.error = e.error;
      r.blocks = level.size();
    }
  }
  return r;
}

real integrated_correlation_time(std::span<const real> series) {
  const std::size_t n = series.size();
  if (n < 3) return 1;
  real mean = 0, scale = 0;
  for (real v : series) mean += v, scale = std::fmax(scale, std::fabs(v));
  mean /= static_cast<real>(n);
  std::vector<real> d(n);
  for (std::size_t i = 0; i < n; ++i) d[i] = series[i] - mean;
  real c0 = 0;
  for (real v : d) c0 += v * v;
  // A constant series (to rounding of its mean): no fluctuation to correlate.
  if (!(c0 > static_cast<real>(n) * (1e-12 * scale) * (1e-12 * scale))) return 1;
  real tau = 1;
  for (std::size_t lag = 1; lag < n; ++lag) {
    real c = 0;  // the biased estimator (divided by n, as c0): positive definite, smaller at long lags
    for (std::size_t i = 0; i + lag < n; ++i) c += d[i] * d[i + lag];
    if (c < 0) break;
    tau += 2 * c / c0;
  }
  return std::fmax(1, tau);
}

SteadyState mser_steady_state(std::span<const real> series, std::size_t batch) {
  if (batch == 0) throw std::invalid_argument("mser_steady_state: batch must be >= 1");
  const std::size_t nb = series.size() / batch;
  SteadyState r;
  if (nb < 4) return r;  // too short to tell
  std::vector<real> y(nb);
  for (std::size_t i = 0; i < nb; ++i) {
    real s = 0;
    for (std::size_t j = 0; j < batch; ++j) s += series[i * batch + j];
    y[i] = s / static_cast<real>(batch);
  }
  // Suffix sums give every truncation's mean and spread in O(n).
  std::vector<real> s1(nb + 1, 0), s2(nb + 1, 0);
  for (std::size_t i = nb; i-- > 0;) {
    s1[i] = s1[i + 1] + y[i];
    s2[i] = s2[i + 1] + y[i] * y[i];
  }
  const std::size_t dmax = nb / 2;
  real best = std::numeric_limits<real>::infinity();
  std::size_t best_d = 0;
  for (std::size_t d = 0; d <= dmax; ++d) {
    const real m = static_cast<real>(nb - d);
    const real ss = std::max<real>(s2[d] - s1[d] * s1[d] / m, 0);
    const real v = ss / (m * m);
    if (v < best) best = v, best_d = d;
  }
  r.start = best_d * batch;
  r.steady = best_d < dmax;
  return r;
}

Drift drift_test(std::span<const real> series) {
  Drift r;
  const std::size_t per = series.size() / kDriftBlocks;
  if (per < 2) return r;
  const BlockedError be = blocked_mean(series, 8);
  const real ratio = be.naive_error > 0 ? be.value.error / be.naive_error : 1;
  r.correlation = real(0.5) * ratio * ratio;
  std::vector<real> x(kDriftBlocks), y(kDriftBlocks);
  for (std::size_t b = 0; b < kDriftBlocks; ++b) {
    real s = 0;
    for (std::size_t j = 0; j < per; ++j) s += series[b * per + j];
    y[b] = s / static_cast<real>(per);
    x[b] = (static_cast<real>(b) + real(0.5)) * static_cast<real>(per);
  }
  const LineFit f = fit_line(x, y);
  const real span = static_cast<real>(per * kDriftBlocks);
  r.tested = true;
  r.change = f.b * span;
  r.change_error = std::sqrt(f.var_b) * span;
  // A noiseless line: any slope is a drift, none is not.
  r.t = f.var_b > 0 ? f.b / std::sqrt(f.var_b) : (f.b != 0 ? std::numeric_limits<real>::infinity() : 0);
  real mean = 0;
  for (real v : y) mean += v / static_cast<real>(kDriftBlocks);
  real diff2 = 0, dev2 = 0;
  for (std::size_t b = 0; b < kDriftBlocks; ++b) {
    dev2 += (y[b] - mean) * (y[b] - mean);
    if (b > 0) diff2 += (y[b] - y[b - 1]) * (y[b] - y[b - 1]);
  }
  r.eta = dev2 > 0 ? diff2 / dev2 : 2;
  r.drifting = std::fabs(r.t) > kDriftStudentT || r.eta < kDriftVonNeumann;
  return r;
}

real LineFit::x_intercept_error() const {
  // x0 = -a/b: dx0/da = -1/b, dx0/db = a/b^2.
  const real da = -1 / b, db = a / (b * b);
  return std::sqrt(std::max<real>(da * da * var_a + db * db * var_b + 2 * da * db * cov_ab, 0));
}

LineFit fit_line(std::span<const real> x, std::span<const real> y, std::span<const real> sigma) {
  if (x.size() != y.size() || (!sigma.empty() && sigma.size() != x.size()))
    throw std::invalid_argument("fit_line: x, y (and sigma) must have the same size");
  LineFit f;
  f.n = x.size();
  if (f.n < 2) throw std::invalid_argument("fit_line: needs at least two points");
  const bool weighted = !sigma.empty();
  real S = 0, Sx = 0, Sy = 0, Sxx = 0, Sxy = 0;
  for (std::size_t i = 0; i < f.n; ++i) {
    real w = 1;
    if (weighted) {
      if (!(sigma[i] > 0)) throw std::invalid_argument("fit_line: every sigma must be > 0");
      w = 1 / (sigma[i] * sigma[i]);
    }
    S += w, Sx += w * x[i], Sy += w * y[i], Sxx += w * x[i] * x[i], Sxy += w * x[i] * y[i];
  }
  const real D = S * Sxx - Sx * Sx;
  if (!(D > 0)) throw std::invalid_argument("fit_line: the x values are all equal");
  f.a = (Sxx * Sy - Sx * Sxy) / D;
  f.b = (S * Sxy - Sx * Sy) / D;
  real chi2 = 0, ss_res = 0, ss_tot = 0, ybar = 0;
  for (std::size_t i = 0; i < f.n; ++i) ybar += y[i];
  ybar /= static_cast<real>(f.n);
  for (std::size_t i = 0; i < f.n; ++i) {
    const real res = y[i] - (f.a + f.b * x[i]);
    chi2 += weighted ? res * res / (sigma[i] * sigma[i]) : res * res;
    ss_res += res * res;
    ss_tot += (y[i] - ybar) * (y[i] - ybar);
  }
  f.chi2 = chi2;
  f.r2 = ss_tot > 0 ? 1 - ss_res / ss_tot : 1;
  // Weighted: the covariance of the weights. Unweighted: scaled by the residual variance.
  const real scale = weighted ? 1 : (f.n > 2 ? chi2 / static_cast<real>(f.n - 2) : 0);
  f.var_a = scale * Sxx / D;
  f.var_b = scale * S / D;
  f.cov_ab = -scale * Sx / D;
  return f;
}

}  // namespace ripples
