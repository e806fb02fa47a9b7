#include "ripples/sim/dispersion.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

#include <fmt/format.h>

namespace ripples {

GrowthPoint with_floor(real k, MeanError fit, real floor) {
  const real f = std::isfinite(floor) ? std::fabs(floor) : 0;
  return {k, fit.mean, std::hypot(fit.error, f), 1, fit.error, f};
}

std::vector<GrowthPoint> combine_realisations(std::span<const GrowthPoint> runs) {
  std::vector<GrowthPoint> out;
  std::vector<bool> used(runs.size(), false);
  for (std::size_t i = 0; i < runs.size(); ++i) {
    if (used[i]) continue;
    std::vector<const GrowthPoint*> same;
    for (std::size_t j = i; j < runs.size(); ++j)
      if (!used[j] && std::fabs(runs[j].k - runs[i].k) <= 1e-12 * std::fabs(runs[i].k)) {
        used[j] = true;
        same.push_back(&runs[j]);
      }
    const auto n = static_cast<real>(same.size());
    real mean = 0, var = 0, e2 = 0, fit2 = 0, floor2 = 0;
    for (const GrowthPoint* p : same) {
      mean += p->sigma / n;
      e2 += p->sigma_error * p->sigma_error / n;
      fit2 += p->fit_error * p->fit_error / n;
      floor2 += p->floor * p->floor / n;
    }
    for (const GrowthPoint* p : same) var += same.size() > 1 ? (p->sigma - mean) * (p->sigma - mean) / (n - 1) : 0;
    out.push_back({runs[i].k, mean, std::sqrt(std::fmax(var, e2) / n), same.size(), std::sqrt(fit2 / n),
                   std::sqrt(floor2 / n)});
  }
  return out;
}

namespace {

// Both forms are a weighted straight line: sigma / k^p = c0 - c1 k^p (errors sigma_error / k^p)
// through the usable points (k > 0, a positive error, a finite sigma), p = 1 for the paper's form
// and 2 for the other. `what` names the fit in the refusal of fewer than 3 points.
LineFit fit_scaled_line(std::span<const GrowthPoint> points, int p, const char* what) {
  std::vector<real> x, y, s;
  for (const GrowthPoint& q : points) {
    if (!(q.k > 0) || !(q.sigma_error > 0) || !std::isfinite(q.sigma)) continue;
    const real kp = p == 1 ? q.k : q.k * q.k;
    x.push_back(kp);
    y.push_back(q.sigma / kp);
    s.push_back(q.sigma_error / kp);
  }
  if (x.size() < 3)
    throw std::invalid_argument(fmt::format("{}: {} usable growth rates, at least 3 needed", what, x.size()));
  return fit_line(x, y, s);
}

}  // namespace

DispersionFit fit_dispersion(std::span<const GrowthPoint> points, MeanError erosion_rate, MeanError q_s) {
  const LineFit f = fit_scaled_line(points, 1, "dispersion fit");  // y = alpha + (-beta) k
  if (!(erosion_rate.mean > 0) || !(q_s.mean > 0))
    throw std::invalid_argument("dispersion fit: needs a positive erosion rate and flux");
  const real alpha = f.a, beta = -f.b;
  DispersionFit r;
  r.alpha = alpha;
  r.beta = beta;
  auto rel2 = [](MeanError m) { return (m.error / m.mean) * (m.error / m.mean); };
  r.a.mean = alpha / erosion_rate.mean;
  r.a.error = std::fabs(r.a.mean) * std::sqrt(f.var_a / (alpha * alpha) + rel2(erosion_rate));
  r.b.mean = beta / q_s.mean;
  r.b.error = std::fabs(r.b.mean) * std::sqrt(f.var_b / (beta * beta) + rel2(q_s));
  // k* = alpha / (2 beta): d k*/d alpha = 1/(2 beta), d k*/d beta = -alpha/(2 beta^2), cov(alpha, beta) = -cov_ab.
  r.k_max.mean = alpha / (2 * beta);
  const real da = 1 / (2 * beta), db = -alpha / (2 * beta * beta);
  r.k_max.error = std::sqrt(std::fmax(da * da * f.var_a + db * db * f.var_b - 2 * da * db * f.cov_ab, 0));
  r.lambda_max.mean = 2 * std::numbers::pi_v<real> / r.k_max.mean;
  r.lambda_max.error = std::fabs(r.lambda_max.mean) * r.k_max.error / std::fabs(r.k_max.mean);
  r.has_maximum = alpha > 0 && beta > 0;
  r.chi2 = f.chi2;
  r.dof = f.n - 2;
  r.error_scale = r.dof > 0 ? std::fmax(1, std::sqrt(r.chi2 / static_cast<real>(r.dof))) : 1;
  return r;
}

K2K4Fit fit_k2_k4(std::span<const GrowthPoint> points) {
  const LineFit f = fit_scaled_line(points, 2, "k^2 - k^4 fit");  // y = A + (-B) k^2
  const std::size_t n = f.n;
  K2K4Fit r;
  r.A = {f.a, std::sqrt(f.var_a), n};
  r.B = {-f.b, std::sqrt(f.var_b), n};
  r.has_maximum = r.A.mean > 0 && r.B.mean > 0;
  r.chi2 = f.chi2;
  r.dof = n - 2;
  // k* = sqrt(A / (2 B)): d k*/d A = k* / (2 A), d k*/d B = -k* / (2 B); cov(A, B) = -cov_ab.
  const real ks = std::sqrt(std::fabs(r.A.mean / (2 * r.B.mean)));
  const real da = ks / (2 * r.A.mean), db = -ks / (2 * r.B.mean);
  r.k_max = {ks, std::sqrt(std::fmax(da * da * f.var_a + db * db * f.var_b - 2 * da * db * f.cov_ab, 0)), n};
  r.lambda_max = {2 * std::numbers::pi_v<real> / ks, 2 * std::numbers::pi_v<real> / ks * r.k_max.error / ks, n};
  return r;
}

std::string dispersion_toml(const DispersionFit& fit, std::span<const GrowthPoint> points, MeanError erosion_rate,
                            MeanError q_s, std::span<const GrowthPoint> speeds, const K2K4Fit* other) {
  if (!speeds.empty() && speeds.size() != points.size())
    throw std::invalid_argument("dispersion_toml: one speed per point, or none");
  std::string t = "# Dispersion relation sigma = a phi_b k - b q_s k^2 (`ripples dispersion`, docs/ripples.md):\n"
                  "# values with their standard errors; k in 1/d, sigma in sqrt(g/d), lambda in d. A point's error\n"
                  "# holds its runs' fit errors and the floor the beds' roughness sets (roughness_floor) in\n"
                  "# quadrature; sigma_parts and speed_parts are those two parts; pull = (sigma - fit) / error.\n";
  auto pair = [&](const char* n, MeanError m) { t += fmt::format("{} = [{:.10g}, {:.6g}]\n", n, m.mean, m.error); };
  pair("a", fit.a);
  pair("b", fit.b);
  pair("k_max", fit.k_max);
  pair("lambda_max", fit.lambda_max);
  t += fmt::format("# false: a phi_b <= 0 or b q_s <= 0, sigma(k) has no maximum and k_max, lambda_max mean nothing\n"
                   "has_maximum = {}\n", fit.has_maximum);
  pair("erosion_rate", erosion_rate);
  pair("q_s", q_s);
  t += fmt::format("chi2 = {:.6g}\ndof = {}\n", fit.chi2, fit.dof);
  t += fmt::format("# the errors above times sqrt(chi2 / dof) when that is above 1\nerror_scale = {:.6g}\n", fit.error_scale);
  auto scaled = [&](const char* n, MeanError m) {
    t += fmt::format("{}_scaled_error = {:.6g}\n", n, m.error * fit.error_scale);
  };
  scaled("a", fit.a);
  scaled("b", fit.b);
  scaled("lambda_max", fit.lambda_max);
  for (std::size_t i = 0; i < points.size(); ++i) {
    const GrowthPoint& p = points[i];
    t += fmt::format("\n[[point]]\nk = {:.10g}\nsigma = [{:.10g}, {:.6g}]\nrealisations = {}\n", p.k, p.sigma,
                     p.sigma_error, p.realisations);
    if (p.floor > 0) t += fmt::format("sigma_parts = [{:.6g}, {:.6g}]\n", p.fit_error, p.floor);
    if (p.sigma_error > 0 && std::isfinite(p.sigma)) t += fmt::format("pull = {:.4g}\n", pull(fit, p));
    if (!speeds.empty()) {
      const GrowthPoint& v = speeds[i];
      t += fmt::format("speed = [{:.10g}, {:.6g}]\n", v.sigma, v.sigma_error);
      if (v.floor > 0) t += fmt::format("speed_parts = [{:.6g}, {:.6g}]\n", v.fit_error, v.floor);
    }
  }
  if (other) {
    t += "\n# The other form, sigma = A k^2 - B k^4 (the models before the paper: a destabilising term of\n"
         "# order k^2), fitted to the same points: its chi2 beside the one above says which form they follow.\n"
         "# k_max = sqrt(A / (2 B)); errors unscaled. false: A <= 0 or B <= 0, no maximum.\n[k2_k4]\n";
    t += fmt::format("A = [{:.10g}, {:.6g}]\nB = [{:.10g}, {:.6g}]\nk_max = [{:.10g}, {:.6g}]\nlambda_max = [{:.10g}, "
                     "{:.6g}]\nhas_maximum = {}\nchi2 = {:.6g}\ndof = {}\n",
                     other->A.mean, other->A.error, other->B.mean, other->B.error, other->k_max.mean, other->k_max.error,
                     other->lambda_max.mean, other->lambda_max.error, other->has_maximum, other->chi2, other->dof);
  }
  return t;
}

}  // namespace ripples
