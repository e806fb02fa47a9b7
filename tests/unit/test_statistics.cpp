// Statistics (analysis/statistics) against closed forms and Monte Carlo: the error of the mean of
// an AR(1) series, the covariance of a straight-line fit, MSER on a transient.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "ripples/analysis/statistics.hpp"

using namespace ripples;

TEST(Statistics, MeanWithErrorOfKnownValues) {
  const std::vector<real> v = {1, 2, 3, 4};
  const MeanError m = mean_with_error(v);
  EXPECT_DOUBLE_EQ(m.mean, 2.5);
  // sample variance 5/3, error sqrt(5/3/4)
  EXPECT_NEAR(m.error, std::sqrt(5.0 / 12.0), 1e-15);
  EXPECT_TRUE(std::isinf(mean_with_error(std::vector<real>{1}).error));
}

TEST(Statistics, BlockingFindsTheCorrelatedErrorOfAnAr1Series) {
  // x_t = rho x_{t-1} + e_t: var(mean) -> sigma_x^2 (1 + rho) / ((1 - rho) n). With rho = 0.9 the
  // naive error is low by sqrt(19) = 4.4. Over 20 series of 2^16 values the blocked error must be
  // within 15 % of the exact one on average (the blocking plateau is biased low by a few % at
  // this length; 15 % leaves room for the spread of 20 estimates, each ~ 10 % scattered).
  std::mt19937_64 rng(7);
  std::normal_distribution<real> e(0, 1);
  const real rho = 0.9;
  const std::size_t n = 1 << 16;
  const real sigma_x2 = 1 / (1 - rho * rho);
  const real exact = std::sqrt(sigma_x2 * (1 + rho) / (1 - rho) / n);
  real ratio = 0, naive = 0;
  for (int rep = 0; rep < 20; ++rep) {
    std::vector<real> x(n);
    real prev = 0;
    for (auto& v : x) v = prev = rho * prev + e(rng);
    const BlockedError b = blocked_mean(x);
    ratio += b.value.error / exact / 20;
    naive += b.naive_error / exact / 20;
  }
  EXPECT_NEAR(ratio, 1, 0.15);
  EXPECT_NEAR(naive, 1 / std::sqrt(19.0), 0.05);
}

TEST(Statistics, MserCutsAnExponentialTransient) {
  // y = 10 exp(-t / 50) + noise(1): the transient is below the noise after ~ 115 samples; MSER
  // must cut between 50 and 400 samples of the 4000, and say steady.
  std::mt19937_64 rng(3);
  std::normal_distribution<real> e(0, 1);
  std::vector<real> y(4000);
  for (std::size_t t = 0; t < y.size(); ++t) y[t] = 10 * std::exp(-static_cast<real>(t) / 50) + e(rng);
  const SteadyState s = mser_steady_state(y, 5);
  EXPECT_TRUE(s.steady);
  EXPECT_GE(s.start, 50u);
  EXPECT_LE(s.start, 400u);
}

TEST(Statistics, MserRefusesADriftingSeries) {
  std::mt19937_64 rng(5);
  std::normal_distribution<real> e(0, 1);
  std::vector<real> y(4000);
  for (std::size_t t = 0; t < y.size(); ++t) y[t] = 0.01 * static_cast<real>(t) + e(rng);
  EXPECT_FALSE(mser_steady_state(y, 5).steady);
}

TEST(Statistics, LineFitIsExactOnALine) {
  const std::vector<real> x = {1, 2, 4, 8}, y = {3, 5, 9, 17};
  const LineFit f = fit_line(x, y);
  EXPECT_NEAR(f.a, 1, 1e-12);
  EXPECT_NEAR(f.b, 2, 1e-12);
  EXPECT_NEAR(f.x_intercept(), -0.5, 1e-12);
  EXPECT_NEAR(f.r2, 1, 1e-12);
}

TEST(Statistics, WeightedLineFitErrorsMatchTheirMonteCarloSpread) {
  // y = 0.5 (x - 3) with noise sigma_i: the fitted b and the intercept x0 = 3 over 4000 draws
  // must scatter as the fit says, to 5 % (the Monte Carlo error of a standard deviation from
  // 4000 draws is 1.1 %; the delta method for x0 is good to O((sigma_b / b)^2) ~ 1 % here).
  std::mt19937_64 rng(11);
  std::normal_distribution<real> e(0, 1);
  const std::vector<real> x = {3.5, 4, 5, 6, 7, 8};
  std::vector<real> sigma = {0.02, 0.03, 0.03, 0.05, 0.05, 0.08};
  std::vector<real> bs, x0s;
  LineFit last;
  for (int rep = 0; rep < 4000; ++rep) {
    std::vector<real> y(x.size());
    for (std::size_t i = 0; i < x.size(); ++i) y[i] = 0.5 * (x[i] - 3) + sigma[i] * e(rng);
    last = fit_line(x, y, sigma);
    bs.push_back(last.b);
    x0s.push_back(last.x_intercept());
  }
  auto sd = [](const std::vector<real>& v) {
    real m = 0, s = 0;
    for (real a : v) m += a / v.size();
    for (real a : v) s += (a - m) * (a - m) / (v.size() - 1);
    return std::sqrt(s);
  };
  EXPECT_NEAR(sd(bs) / std::sqrt(last.var_b), 1, 0.05);
  EXPECT_NEAR(sd(x0s) / last.x_intercept_error(), 1, 0.05);
}
