#include "ripples/studies/dispersion_study.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <stdexcept>

#include <fmt/format.h>

#include "ripples/analysis/bed_analysis.hpp"
#include "ripples/config/config.hpp"
#include "ripples/config/toml_file.hpp"
#include "ripples/io/h5.hpp"
#include "ripples/io/run_output.hpp"
#include "ripples/setup/params.hpp"
#include "ripples/studies/sweep.hpp"

namespace ripples {

toml::table dispersion_table(const DispersionFit& fit, std::span<const GrowthPoint> points, MeanError erosion_rate,
                             MeanError q_s, std::span<const GrowthPoint> speeds, const K2K4Fit* other) {
  if (!speeds.empty() && speeds.size() != points.size())
    throw std::invalid_argument("dispersion_toml: one speed per point, or none");
  toml::table t;
  auto pair = [](toml::table& into, const char* n, MeanError m) { into.insert(n, toml_pair(m.mean, m.error)); };
  auto num = [](toml::table& into, const char* n, real v) { into.insert(n, static_cast<double>(v)); };
  pair(t, "a", fit.a);
  pair(t, "b", fit.b);
  pair(t, "k_max", fit.k_max);
  pair(t, "lambda_max", fit.lambda_max);
  t.insert("has_maximum", fit.has_maximum);
  pair(t, "erosion_rate", erosion_rate);
  pair(t, "q_s", q_s);
  num(t, "chi2", fit.chi2);
  t.insert("dof", static_cast<std::int64_t>(fit.dof));
  num(t, "error_scale", fit.error_scale);
  num(t, "a_scaled_error", fit.a.error * fit.error_scale);
  num(t, "b_scaled_error", fit.b.error * fit.error_scale);
  num(t, "lambda_max_scaled_error", fit.lambda_max.error * fit.error_scale);
  toml::array pts;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const GrowthPoint& p = points[i];
    toml::table pt;
    num(pt, "k", p.k);
    pt.insert("sigma", toml_pair(p.sigma, p.sigma_error));
    pt.insert("realisations", static_cast<std::int64_t>(p.realisations));
    if (p.floor > 0) pt.insert("sigma_parts", toml_pair(p.fit_error, p.floor));
    if (p.sigma_error > 0 && std::isfinite(p.sigma)) num(pt, "pull", pull(fit, p));
    if (!speeds.empty()) {
      const GrowthPoint& v = speeds[i];
      pt.insert("speed", toml_pair(v.sigma, v.sigma_error));
      if (v.floor > 0) pt.insert("speed_parts", toml_pair(v.fit_error, v.floor));
    }
    pts.push_back(std::move(pt));
  }
  t.insert("point", std::move(pts));
  if (other) {
    toml::table o;
    pair(o, "A", other->A);
    pair(o, "B", other->B);
    pair(o, "k_max", other->k_max);
    pair(o, "lambda_max", other->lambda_max);
    o.insert("has_maximum", other->has_maximum);
    num(o, "chi2", other->chi2);
    o.insert("dof", static_cast<std::int64_t>(other->dof));
    t.insert("k2_k4", std::move(o));
  }
  return t;
}

namespace {
const char* const kDispersionHeader =
    "Dispersion relation sigma = a phi_b k - b q_s k^2 (`ripples dispersion`, docs/ripples.md):\n"
    "values as [value, standard error]; k in 1/d, sigma in sqrt(g/d), speeds in sqrt(g d), lambda in d.\n"
    "has_maximum = false: a phi_b <= 0 or b q_s <= 0, and k_max, lambda_max mean nothing. *_scaled_error:\n"
    "the errors times error_scale = sqrt(chi2 / dof) when that is above 1. [[point]]: one per k, the mean\n"
    "of its runs; its error holds the runs' fit errors and the floor the beds' roughness sets in\n"
    "quadrature (sigma_parts, speed_parts: those two parts); pull = (sigma - fit) / error.\n"
    "[k2_k4]: the other form, sigma = A k^2 - B k^4, fitted to the same points (errors unscaled).\n"
    "[[run]]: each run behind the points, its folder relative to this one, sigma and speed as\n"
    "[value, fit error, roughness floor]. [with]: the folders of --with; [flat_bed]: the run of --flat-bed.";
}  // namespace

std::string dispersion_toml(const DispersionFit& fit, std::span<const GrowthPoint> points, MeanError erosion_rate,
                            MeanError q_s, std::span<const GrowthPoint> speeds, const K2K4Fit* other) {
  return toml_text(dispersion_table(fit, points, erosion_rate, q_s, speeds, other), kDispersionHeader);
}

namespace {

// power of Z(x, t) - Z(x, 0) over the last tenth of its profiles (emerged_mode, emergence_window).
struct Emerged {
  Mode mode;
  ModeSignificance significance;  // against the roughness around it
  real t0 = 0, t1 = 0, length = 0;
  std::size_t profiles = 0;
};
Emerged emerged_wavelength(const std::string& run_dir) {
  const std::string path = (std::filesystem::path(run_dir) / "run.h5").string();
  h5::File f = h5::File::open_read(path);
  const std::vector<real> t = h5::read_vector<real>(f, "/bed_elevation/time");
  if (t.size() < 2) throw std::runtime_error(fmt::format("--flat-bed: {} has {} bed profiles, at least 2 needed", path, t.size()));
  const Config c = load_config_file((std::filesystem::path(run_dir) / "config.toml").string());
  const std::size_t count = emergence_window(t.size()), first = t.size() - count;
  const std::vector<std::vector<real>> z0 = h5::read_rows(f, "/bed_elevation/Z", 0, 1);
  const std::vector<std::vector<real>> rows = h5::read_rows(f, "/bed_elevation/Z", first, count);
  const Emergence e = emergence(z0[0], rows, c.domain.lx);
  return {e.mode, e.significance, t[first], t.back(), c.domain.lx, count};
}

// p relative to base, as the paths are laid out (lexically: a run linked into a folder stays there).
std::string relative_to(const std::filesystem::path& p, const std::filesystem::path& base) {
  return std::filesystem::absolute(p).lexically_normal().lexically_relative(
      std::filesystem::absolute(base).lexically_normal()).generic_string();
}

// What the dispersion fit takes from each finished sine-bed run: sigma and c of its mode, with
// q_s and phi_b of the run.
struct DispersionRuns {
  std::vector<GrowthPoint> sigma, speed;
  std::vector<std::filesystem::path> dirs;  // the run of each sigma, speed
  std::vector<real> er, q;
  std::size_t count = 0;
  void append(const DispersionRuns& o) {
    sigma.insert(sigma.end(), o.sigma.begin(), o.sigma.end());
    speed.insert(speed.end(), o.speed.begin(), o.speed.end());
    dirs.insert(dirs.end(), o.dirs.begin(), o.dirs.end());
    er.insert(er.end(), o.er.begin(), o.er.end());
    q.insert(q.end(), o.q.begin(), o.q.end());
    count += o.count;
  }
};

void add_dispersion_run(const Config& c, const std::filesystem::path& run_dir, const TransportSummary& summary,
                        DispersionRuns& out) {
  h5::File f = h5::File::open_read((run_dir / "run.h5").string());
  // The growth rate fitted again from the run's recorded amplitudes of its mode (the run's own
  // summary holds the same fit, by the estimator of the binary that ran it).
  const std::vector<real> t = h5::read_vector<real>(f, "/bed_analysis/time");
  const std::vector<real> a = h5::read_vector<real>(f, "/bed_analysis/mode_amplitude");
  const std::vector<real> ph = h5::read_vector<real>(f, "/bed_analysis/mode_phase");
  std::vector<real> tw, aw, pw;
  for (std::size_t i = 0; i < t.size() && i < a.size() && i < ph.size(); ++i)
    if (t[i] + 1e-9 >= c.output.average_start && a[i] > 0) tw.push_back(t[i]), aw.push_back(a[i]), pw.push_back(ph[i]);
  if (tw.size() < 3) {
    fmt::print(stderr, "ripples: dispersion: {} has {} bed samples from output.average_start = {}: left out\n",
               run_dir.string(), tw.size(), c.output.average_start);
    return;
  }
  const MeanError g = growth_rate(tw, aw);
  const real k = 2 * std::numbers::pi / (c.domain.lx / c.bed.wavenumber_mode);
  const MeanError v = phase_speed(tw, pw, k);  // the mode's speed, from its phase drift
  // The floor the bed's roughness sets on both (roughness_floor): from the profiles at the fit's
  // first and last samples, as the run's own summary; it adds to the fits' errors in quadrature.
  const std::vector<real> tz = h5::read_vector<real>(f, "/bed_elevation/time");
  std::size_t i0 = 0;
  while (i0 < tz.size() && tz[i0] + 1e-9 < tw.front()) ++i0;
  RoughnessFloor fl{0, 0};  // none without profiles (with_floor counts a NaN as 0 too)
  if (i0 + 1 < tz.size()) {
    const std::vector<std::vector<real>> z0 = h5::read_rows(f, "/bed_elevation/Z", i0, 1),
                                         z1 = h5::read_rows(f, "/bed_elevation/Z", tz.size() - 1, 1);
    real mean_amp = 0;
    for (real a_i : aw) mean_amp += a_i / static_cast<real>(aw.size());
    fl = roughness_floor(z0[0], z1[0], static_cast<std::size_t>(c.bed.wavenumber_mode), mean_amp,
                         tw.back() - tw.front(), c.domain.lx);
  }
  out.sigma.push_back(with_floor(k, g, fl.sigma));
  out.speed.push_back(with_floor(k, v, fl.speed));
  out.dirs.push_back(run_dir);
  if (std::isfinite(summary.erosion_rate) && summary.erosion_rate_error > 0) {
    out.er.push_back(summary.erosion_rate);
    out.q.push_back(summary.q_s);
  }
  ++out.count;
}

// `--with DIR`: the finished runs of another `ripples dispersion` folder at the same wind (another
// box, other beds), measured as this sweep's own. A different wind (s, R or u_*) is refused: its
// sigma(k) is another curve.
std::size_t add_dispersion_folder(const std::string& dir, const WindParams& wind, DispersionRuns& out) {
  namespace fs = std::filesystem;
  std::vector<fs::path> runs;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (e.is_directory() && e.path().filename().string().find("_wavenumber_mode=") != std::string::npos &&
        fs::exists(e.path() / "summary.toml"))
      runs.push_back(e.path());
  if (ec) throw ConfigError(fmt::format("dispersion: --with {}: cannot read the folder ({})", dir, ec.message()));
  std::sort(runs.begin(), runs.end());
  if (runs.empty())
    throw ConfigError(fmt::format("dispersion: --with {}: no finished sine-bed run in it (a folder "
                                  "NNN_wavenumber_mode=M with a summary.toml, as `ripples dispersion` writes)",
                                  dir));
  for (const fs::path& r : runs) {
    const Config c = load_config_file((r / "config.toml").string());
    if (c.bed.shape != BedShape::sine)
      throw ConfigError(fmt::format("dispersion: --with {}: {} is not a sine bed", dir, r.filename().string()));
    const WindParams w = make_wind_params(c.wind);
    auto same = [](real x, real y) { return std::fabs(x - y) <= 1e-9 * std::fmax(std::fabs(x), std::fabs(y)); };
    if (!same(w.u_star, wind.u_star) || !same(w.density_ratio, wind.density_ratio) || !same(w.reynolds, wind.reynolds))
      throw ConfigError(fmt::format(
          "dispersion: --with {}: {} has u_* = {:.6g}, s = {:.6g}, R = {:.6g}, this sweep u_* = {:.6g}, s = {:.6g}, "
          "R = {:.6g}: runs at different winds do not share one sigma(k)",
          dir, r.filename().string(), w.u_star, w.density_ratio, w.reynolds, wind.u_star, wind.density_ratio,
          wind.reynolds));
    add_dispersion_run(c, r, read_summary_toml((r / "summary.toml").string()), out);
  }
  return runs.size();
}

}  // namespace

// Sine beds of several modes at one wind; sigma(k) from each run's followed mode, fitted by
// sigma = a phi_b k - b q_s k^2 with phi_b and q_s the means of the runs' own measurements.
int run_dispersion(const std::string& case_file, const std::string& dir, const std::vector<int>& modes,
                   double amplitude, std::optional<double> duration, std::size_t jobs, const std::string& flat_bed,
                   const std::vector<std::uint64_t>& seeds, const std::vector<std::string>& with, bool fit_only,
                   const std::string& executable, const StudyStep& step) {
  std::string origin, base_dir;
  const std::string text = read_case(case_file, origin, base_dir);
  if (modes.size() < 3 && with.empty())
    throw ConfigError("dispersion: give at least three --modes (or fewer, with --with folders that hold the others)");
  if (modes.empty()) throw ConfigError("dispersion: give at least one --modes");
  std::vector<std::pair<std::string, std::string>> fixed = {{"bed.shape", "\"sine\""},
                                                            {"bed.amplitude", fmt::format("{:.17g}", amplitude)}};
  if (duration) fixed.emplace_back("time.duration", fmt::format("{:.17g}", *duration));
  std::vector<std::string> values;
  for (int m : modes) values.push_back(std::to_string(m));
  // With --seeds, each mode is run on several beds (realisations): a grid of mode x seed.
  std::vector<std::pair<std::string, std::vector<std::string>>> grid = {{"bed.wavenumber_mode", values}};
  if (!seeds.empty()) {
    std::vector<std::string> sv;
    for (std::uint64_t sd : seeds) sv.push_back(std::to_string(sd));
    grid.emplace_back("bed.seed", sv);
  }
  SweepPlan plan = make_sweep(text, origin, base_dir, fixed, grid, dir);
  plan.jobs = jobs;
  const WindParams wind = make_wind_params(plan.runs.front().config.wind);
  // The other folders are read before anything runs: a wrong one stops the sweep at once.
  DispersionRuns others;
  std::vector<std::size_t> with_runs;
  std::vector<std::filesystem::path> seen = {std::filesystem::weakly_canonical(dir)};
  for (const std::string& w : with) {
    // The output folder itself, or a folder given twice, would count its runs twice.
    const std::filesystem::path canon = std::filesystem::weakly_canonical(w);
    if (std::find(seen.begin(), seen.end(), canon) != seen.end())
      throw ConfigError(fmt::format("dispersion: --with {}: {}; its runs would count twice", w,
                                    canon == seen.front() ? "the output folder itself" : "given twice"));
    seen.push_back(canon);
    with_runs.push_back(add_dispersion_folder(w, wind, others));
  }
  // Nothing runs with --fit-only: the fit of the runs already finished (a sweep still going, or stopped).
  if (fit_only && !std::filesystem::is_directory(dir))
    throw ConfigError(fmt::format("dispersion: --fit-only: {} is not a folder of runs", dir));
  const StepResult step_result = fit_only ? StepResult{0, true} : run_study_step(plan, step, "dispersion", executable);
  if (!step_result.fit) return step_result.code;
  const int code = step_result.code;
  DispersionRuns m;
  std::size_t done = 0;
  for (const SweepRow& row : read_sweep_results(plan)) {
    if (!row.finished) continue;
    ++done;
    add_dispersion_run(row.run->config, std::filesystem::path(dir) / row.run->name, row.summary, m);
  }
  if (fit_only)
    fmt::print("dispersion --fit-only: {} of the {} runs of {} are finished; nothing is run\n", done, plan.runs.size(),
               dir);
  const std::size_t own = m.count;
  m.append(others);
  if (m.er.empty()) throw std::runtime_error("dispersion: no run measured an erosion rate and a flux");
  const std::vector<GrowthPoint> pts = combine_realisations(m.sigma), speeds = combine_realisations(m.speed);
  if (pts.size() < 3)
    throw std::runtime_error(fmt::format("dispersion: {} wavenumbers measured ({} runs here, {} from --with), the fit "
                                         "needs at least 3",
                                         pts.size(), own, others.count));
  const MeanError phib = mean_with_error(m.er), qs = mean_with_error(m.q);
  const DispersionFit fit = fit_dispersion(pts, phib, qs);
  const K2K4Fit other = fit_k2_k4(pts);
  const std::string path = (std::filesystem::path(dir) / "dispersion.toml").string();
  toml::table doc = dispersion_table(fit, pts, phib, qs, speeds, &other);
  if (!with.empty()) {
    // Runs of other folders at the same wind fitted with this folder's: each folder relative to
    // this one (so that the folders can be moved together), with the number of its runs taken.
    toml::table w;
    toml::array folders, runs;
    for (const std::string& f : with) folders.push_back(relative_to(f, dir));
    for (std::size_t n : with_runs) runs.push_back(static_cast<std::int64_t>(n));
    w.insert("folders", std::move(folders));
    w.insert("runs", std::move(runs));
    w.insert("own_runs", static_cast<std::int64_t>(own));
    doc.insert("with", std::move(w));
  }
  // Each run behind the points, so that a bed's own values need no run.h5 (whose summary holds the
  // estimate of the binary that ran it).
  toml::array runs;
  for (std::size_t i = 0; i < m.sigma.size(); ++i) {
    const GrowthPoint &g = m.sigma[i], &v = m.speed[i];
    toml::table r;
    r.insert("path", relative_to(m.dirs[i], dir));
    r.insert("k", static_cast<double>(g.k));
    r.insert("sigma", toml::array{static_cast<double>(g.sigma), static_cast<double>(g.fit_error), static_cast<double>(g.floor)});
    r.insert("speed", toml::array{static_cast<double>(v.sigma), static_cast<double>(v.fit_error), static_cast<double>(v.floor)});
    runs.push_back(std::move(r));
  }
  doc.insert("run", std::move(runs));
  std::optional<Emerged> em;
  if (!flat_bed.empty()) {
    em = emerged_wavelength(flat_bed);
    // The pattern that emerged from the flat bed: the mode of largest mean power of Z(x, t) - Z(x, 0)
    // over the run's last tenth. Its wavelength is known to the spacing of the box's modes: L/m
    // within L/(m +- 1/2). power_ratio: its power over the mean of the modes around it;
    // false_alarm: the probability that the largest of the box's modes stands out so far by chance
    // (an upper bound; nan: too few modes around it).
    const real lo = em->length / (static_cast<real>(em->mode.m) + 0.5), hi = em->length / (static_cast<real>(em->mode.m) - 0.5);
    toml::table fb;
    fb.insert("run", flat_bed);
    fb.insert("time", toml_pair(em->t0, em->t1));
    fb.insert("profiles", static_cast<std::int64_t>(em->profiles));
    fb.insert("mode", static_cast<std::int64_t>(em->mode.m));
    fb.insert("wavelength", static_cast<double>(em->mode.wavelength));
    fb.insert("wavelength_range", toml_pair(lo, hi));
    fb.insert("amplitude", static_cast<double>(em->mode.amplitude));
    fb.insert("power_ratio", static_cast<double>(em->significance.ratio));
    fb.insert("false_alarm", static_cast<double>(em->significance.false_alarm));
    doc.insert("flat_bed", std::move(fb));
  }
  std::ofstream(path) << toml_text(doc, kDispersionHeader);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const GrowthPoint& p = pts[i];
    const GrowthPoint& v = speeds[i];
    auto parts = [](const GrowthPoint& q) {
      return q.floor > 0 ? fmt::format(" (fit {:.2g}, roughness floor {:.2g})", q.fit_error, q.floor) : std::string();
    };
    fmt::print("  k = {:.5f} 1/d (lambda = {:.1f} d): sigma = {:.4g} +- {:.2g}{} sqrt(g/d) (pull {:+.2g}), c = {:.3g} +- "
               "{:.2g}{} sqrt(g d){}\n",
               p.k, 2 * std::numbers::pi / p.k, p.sigma, p.sigma_error, parts(p), pull(fit, p), v.sigma, v.sigma_error, parts(v),
               p.realisations > 1 ? fmt::format(" ({} realisations)", p.realisations) : std::string());
  }
  const std::string most = fit.has_maximum ? fmt::format("most unstable wavelength {:.1f} +- {:.1f} d", fit.lambda_max.mean,
                                                          fit.lambda_max.error)
                                           : std::string("no most unstable wavelength (a <= 0 or b <= 0)");
  fmt::print("sigma = a phi_b k - b q_s k^2: a = {:.3g} +- {:.2g}, b = {:.3g} +- {:.2g} (phi_b = {:.4g}, q_s = {:.4g}); "
             "{} (chi2 = {:.3g} for {} dof); written to {}\n",
             fit.a.mean, fit.a.error, fit.b.mean, fit.b.error, phib.mean, qs.mean, most, fit.chi2, fit.dof, path);
  if (fit.dof > 0 && fit.chi2 > 2 * static_cast<double>(fit.dof)) {
    const double sc = fit.error_scale;
    fmt::print("the growth rates scatter {:.3g} times more than their errors: with the errors scaled so, a = {:.3g} +- {:.2g}, "
               "b = {:.3g} +- {:.2g}, lambda* = {:.1f} +- {:.1f} d\n",
               sc, fit.a.mean, fit.a.error * sc, fit.b.mean, fit.b.error * sc, fit.lambda_max.mean, fit.lambda_max.error * sc);
  }
  fmt::print("the other form, sigma = A k^2 - B k^4: chi2 = {:.3g} for {} dof (the paper's: {:.3g}), {}\n", other.chi2,
             other.dof, fit.chi2,
             other.has_maximum ? fmt::format("most unstable wavelength {:.1f} +- {:.1f} d", other.lambda_max.mean,
                                             other.lambda_max.error)
                               : std::string("no maximum"));
  if (em)
    fmt::print("flat bed {}: mode {} emerged (wavelength {:.1f} d, amplitude {:.3g} d, t = {:.0f} .. {:.0f}; {:.3g} times "
               "the power around it, false-alarm probability {:.2g}{}); {}\n",
               flat_bed, em->mode.m, em->mode.wavelength, em->mode.amplitude, em->t0, em->t1, em->significance.ratio,
               em->significance.false_alarm,
               em->significance.false_alarm < 0.01 ? "" : ": it may be the largest of the roughness by chance", most);
  return code;
}
}  // namespace ripples
