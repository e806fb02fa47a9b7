#include "ripples/studies/threshold_study.hpp"

#include <filesystem>
#include <fstream>
#include <stdexcept>

#include <fmt/format.h>

#include "ripples/config/config.hpp"
#include "ripples/config/toml_file.hpp"
#include "ripples/studies/sweep.hpp"

namespace ripples {

std::string threshold_toml(const ThresholdFit& fit, real density_ratio, real reynolds) {
  toml::table t;
  t.insert("density_ratio", static_cast<double>(density_ratio));
  t.insert("reynolds", static_cast<double>(reynolds));
  t.insert("u_threshold", toml_pair(fit.u_threshold, fit.u_threshold_error));
  t.insert("prefactor", toml_pair(fit.prefactor, fit.prefactor_error));
  t.insert("chi2", static_cast<double>(fit.chi2));
  t.insert("dof", static_cast<std::int64_t>(fit.dof));
  t.insert("r2", static_cast<double>(fit.r2));
  toml::array points;
  for (const ThresholdPoint& p : fit.points) {
    toml::table pt;
    pt.insert("u_star", static_cast<double>(p.u_star));
    pt.insert("q_s", toml_pair(p.q_s == p.q_s ? p.q_s : 0.0, p.q_s_error == p.q_s_error ? p.q_s_error : 0.0));
    pt.insert("steady", p.steady);
    pt.insert("used", p.used);
    if (!p.used) pt.insert("why", p.why);
    points.push_back(std::move(pt));
  }
  t.insert("point", std::move(points));
  return toml_text(t, "Transport threshold measured by `ripples threshold` (docs/transport.md): q_s = A (u_* - u_th)^2,\n"
                      "fitted as sqrt(q_s) against u_*; values with their standard errors, u in sqrt(g d).");
}

int run_threshold(const std::string& case_file, const std::string& dir, const std::vector<double>& u_stars,
                  std::optional<double> duration, std::size_t jobs, std::optional<double> spin_up,
                  double spin_up_duration, const std::string& executable, const StudyStep& step) {
  std::string origin, base_dir;
  const std::string text = read_case(case_file, origin, base_dir);
  std::vector<std::pair<std::string, std::string>> fixed = {{"wind.shields", "0"}, {"wind.u_star_over_threshold", "0"}};
  if (duration) fixed.emplace_back("time.duration", fmt::format("{:.17g}", *duration));
  if (u_stars.size() < 2) throw ConfigError("threshold: give at least two values of --u-star");
  for (std::size_t a = 0; a < u_stars.size(); ++a)
    for (std::size_t b = 0; b < a; ++b)
      if (u_stars[a] == u_stars[b])
        throw ConfigError(fmt::format("threshold: --u-star lists {} twice: each value is one run (several beds at one "
                                      "wind: ripples sweep with bed.seed)",
                                      u_stars[a]));
  using Kind = StudyStep::Kind;
  if (step.kind == Kind::spin_up && !spin_up) throw ConfigError("threshold: --spin-up-only needs --spin-up");
  if (spin_up) {
    // One run at the spin-up wind; every run then starts from its final state, in transport, so
    // that u_* below the static threshold (where a bed at rest never moves) still measure q_s.
    std::vector<std::pair<std::string, std::string>> spin = {
        {"wind.shields", "0"}, {"wind.u_star_over_threshold", "0"}, {"time.duration", fmt::format("{:.17g}", spin_up_duration)},
};
    SweepPlan sp = make_sweep(text, origin, base_dir, spin, {{"wind.u_star", {fmt::format("{:.17g}", *spin_up)}}},
                              (std::filesystem::path(dir) / "spin-up").string());
    const std::string bed = (std::filesystem::path(sp.dir) / sp.runs[0].name / "final_bed.h5").string();
    // A point (an array task) starts from the spin-up's bed, which a job before the array makes.
    if (step.kind == Kind::point && !std::filesystem::exists(bed))
      throw std::runtime_error(fmt::format("threshold --point: the spin-up run has not finished ({} is missing): "
                                           "run --spin-up-only first",
                                           bed));
    if ((step.kind == Kind::all || step.kind == Kind::spin_up) && !std::filesystem::exists(bed)) {
      const SweepOutcome o = run_sweep(sp, executable);
      if (o.failed > 0) throw std::runtime_error("threshold: the spin-up run failed: " + o.failures[0]);
    }
    if (step.kind == Kind::spin_up) {
      fmt::print("threshold --spin-up-only: the spin-up run's final state is {}\n", bed);
      return 0;
    }
    fixed.emplace_back("bed.source", "\"file\"");
    fixed.emplace_back("bed.file", fmt::format("\"{}\"", std::filesystem::absolute(bed).string()));
  }
  std::vector<std::string> values;
  for (double u : u_stars) values.push_back(fmt::format("{:.17g}", u));
  SweepPlan plan = make_sweep(text, origin, base_dir, fixed, {{"wind.u_star", values}}, dir);
  plan.jobs = jobs;
  const WindConfig& w = plan.runs.front().config.wind;
  const StepResult step_result = run_study_step(plan, step, "threshold", executable, spin_up.has_value());
  if (!step_result.fit) return step_result.code;
  const int code = step_result.code;
  std::vector<ThresholdPoint> pts;
  for (const SweepRow& row : read_sweep_results(plan)) {
    if (!row.finished) continue;
    ThresholdPoint p;
    p.u_star = row.run->config.wind.u_star;
    p.q_s = row.summary.q_s;
    p.q_s_error = row.summary.q_s_error;
    p.steady = row.summary.steady;
    pts.push_back(p);
  }
  const ThresholdFit fit = fit_threshold(pts);
  const std::string path = (std::filesystem::path(dir) / "threshold.toml").string();
  std::ofstream(path) << threshold_toml(fit, w.density_ratio, w.reynolds);
  for (const ThresholdPoint& p : fit.points)
    fmt::print("  u_* = {:<6g} q_s = {:.4g} +- {:.2g}{}\n", p.u_star, p.q_s, p.q_s_error,
               p.used ? "" : "  (left out: " + p.why + ")");
  fmt::print("u_th = {:.4f} +- {:.4f} sqrt(g d) at s = {:g}, R = {:g}; q_s = A (u_* - u_th)^2 with A = {:.4g} +- {:.2g} "
             "(chi2 = {:.3g} for {} degrees of freedom); written to {}\n",
             fit.u_threshold, fit.u_threshold_error, w.density_ratio, w.reynolds, fit.prefactor, fit.prefactor_error,
             fit.chi2, fit.dof, path);
  return code;
}

}  // namespace ripples
