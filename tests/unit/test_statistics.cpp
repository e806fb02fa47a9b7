// Statistics (analysis/statistics) against closed forms and Monte Carlo: the error of the mean of
// an AR(1) series, the covariance of a straight-line fit, MSER on a transient.
#include <gtest/gtest.h>

#include <cstdio>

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

TEST(Statistics, DriftTestFalseAlarmRateIsTwoPercent) {
  // White noise is steady. Each of the two tests is calibrated to call 1 % of such series
  // drifting: over 2000 series each count is binomial(2000, 0.01), mean 20, sd 4.4, and 5..40
  // is 3.4 sd or more either side (a wrong critical value, e.g. the normal 2.58 instead of
  // Student's 3.17, gives ~3 % = 60; von Neumann's 5 % point 1.13 gives 100). Either test:
  // at most 2 %, at least 1 % (they overlap): 15..70.
  std::mt19937_64 rng(11);
  std::normal_distribution<real> e(0, 1);
  std::vector<real> y(800);
  int trend = 0, slow = 0, either = 0;
  for (int k = 0; k < 2000; ++k) {
    for (real& v : y) v = 2 + e(rng);
    const Drift d = drift_test(y);
    ASSERT_TRUE(d.tested);
    trend += std::fabs(d.t) > kDriftStudentT;
    slow += d.eta < kDriftVonNeumann;
    either += d.drifting;
  }
  std::printf("2000 white-noise series: %d trend alarms, %d slow-variation alarms, %d either\n", trend, slow, either);
  EXPECT_GE(trend, 5);
  EXPECT_LE(trend, 40);
  EXPECT_GE(slow, 5);
  EXPECT_LE(slow, 40);
  EXPECT_GE(either, 15);
  EXPECT_LE(either, 70);
}

TEST(Statistics, DriftTestMeasuresALinearTrend) {
  // y = 0.002 t + noise(1) over 4000 samples: a change of 8 over the series. The fitted change
  // must agree with 8 within 3 of its own errors, and be called a drift.
  std::mt19937_64 rng(13);
  std::normal_distribution<real> e(0, 1);
  std::vector<real> y(4000);
  for (std::size_t t = 0; t < y.size(); ++t) y[t] = 0.002 * static_cast<real>(t) + e(rng);
  const Drift d = drift_test(y);
  EXPECT_TRUE(d.drifting);
  EXPECT_NEAR(d.change, 8, 3 * d.change_error);
  EXPECT_LT(d.change_error, 1);  // 12 blocks of 333 samples: block-mean sd 0.055, change error ~0.1
}

TEST(Statistics, DriftTestSeesARelaxationThatMserMisses) {
  // A start-up that relaxes on a time comparable with the run (y = 2 + 0.8 exp(-t / 1500) +
  // noise(0.3), 4000 samples). MSER searches the first half only; the drift test of what it keeps
  // must see the decay (0.8 (e^{-s/1500} - e^{-4000/1500}) with s the cut, > 0.2 for any cut in
  // the first half, against a change error of ~0.02).
  std::mt19937_64 rng(17);
  std::normal_distribution<real> e(0, 0.3);
  std::vector<real> y(4000);
  for (std::size_t t = 0; t < y.size(); ++t) y[t] = 2 + 0.8 * std::exp(-static_cast<real>(t) / 1500) + e(rng);
  const SteadyState s = mser_steady_state(y, 5);
  const Drift d = drift_test(std::span<const real>(y).subspan(s.start));
  EXPECT_TRUE(d.drifting);
  EXPECT_LT(d.change, 0);
}

TEST(Statistics, DriftTestSeesAHumpThatALineMisses) {
  // The default case's overshoot seen from inside it: a hump of 0.5 in the first half, symmetric
  // enough that a straight line through it is flat within its error, on noise(0.3). The block
  // means (sd 0.016) follow the hump: von Neumann's ratio is far below its 1 % point.
  std::mt19937_64 rng(19);
  std::normal_distribution<real> e(0, 0.3);
  std::vector<real> y(4000);
  for (std::size_t t = 0; t < y.size(); ++t) {
    const real u = (static_cast<real>(t) - 2000) / 700;
    y[t] = 2 + 0.5 * std::exp(-u * u) + e(rng);
  }
  const Drift d = drift_test(y);
  ASSERT_TRUE(d.tested);
  EXPECT_LT(std::fabs(d.t), kDriftStudentT);  // the line does not see it
  EXPECT_LT(d.eta, kDriftVonNeumann);
  EXPECT_TRUE(d.drifting);
}

TEST(Statistics, DriftTestStaysCalibratedOnCorrelatedNoise) {
  // AR(1) noise with an integrated correlation time of 20 samples ((1 + a) / (1 - a) / 2 = 20),
  // 4000 samples: 200 correlation times, blocks of 16. Adjacent block means are then correlated
  // by ~tau / block = 6 %, which lowers von Neumann's ratio a little: over 1000 series the rate of
  // false drifts must stay below 4 % (2 % nominal; binomial sd at 4 %: 0.6 %), and the reported
  // correlation time must be near 20 (blocking, 8 blocks at least: within 25 %, its scatter).
  std::mt19937_64 rng(23);
  std::normal_distribution<real> e(0, 1);
  const real a = (40 - 1) / real(40 + 1);
  std::vector<real> y(4000);
  int alarms = 0;
  real tau = 0;
  for (int k = 0; k < 1000; ++k) {
    real v = 0;
    for (real& x : y) x = v = a * v + e(rng);
    const Drift d = drift_test(y);
    alarms += d.drifting;
    tau += d.correlation / 1000;
  }
  std::printf("1000 AR(1) series: %d alarms, mean correlation time %.1f samples\n", alarms, tau);
  EXPECT_LT(alarms, 40);
  EXPECT_NEAR(tau, 20, 5);
}

TEST(Statistics, DriftTestSaysNothingOfATooShortSeries) {
  const std::vector<real> y = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20, 21, 22, 23};
  EXPECT_FALSE(drift_test(y).tested);
  EXPECT_FALSE(drift_test(y).drifting);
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

TEST(Statistics, IntegratedCorrelationTimeOfAnAr1Series) {
  // x_t = rho x_{t-1} + e_t has tau = 1 + 2 sum rho^l = (1 + rho) / (1 - rho): 19 for rho = 0.9.
  // Over 20 series of 2^16 values the mean estimate must be within 10 % of it: one estimate
  // scatters by ~sqrt(2 (2 W + 1) / n) ~ 8 % with a window W of ~100 lags (Sokal), so the mean of
  // 20 by ~2 %, and cutting the sum at the first negative lag drops a tail of rho^W ~ 1e-5.
  // Independent samples: 1, within the few lags a white series stays positive (each lag's
  // correlation scatters by 1/sqrt(n) = 0.004).
  std::mt19937_64 rng(8);
  std::normal_distribution<real> e(0, 1);
  const std::size_t n = 1 << 16;
  for (const real rho : {0.9, 0.0}) {
    const real exact = (1 + rho) / (1 - rho);
    real mean = 0;
    for (int rep = 0; rep < 20; ++rep) {
      std::vector<real> x(n);
      real prev = 0;
      for (auto& v : x) v = prev = rho * prev + e(rng);
      const real tau = integrated_correlation_time(x);
      EXPECT_GE(tau, 1);
      mean += tau / 20;
    }
    std::printf("rho %.1f: tau %.4g (exact %.4g)\n", rho, mean, exact);
    if (rho > 0)
      EXPECT_NEAR(mean / exact, 1, 0.10);
    else
      EXPECT_LT(mean, 1.05);
  }
  // Too short or constant: 1.
  EXPECT_EQ(integrated_correlation_time(std::vector<real>{1, 2}), 1);
  EXPECT_EQ(integrated_correlation_time(std::vector<real>(10, 3.0)), 1);
}
