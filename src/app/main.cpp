// ripples: the command line. Exit codes: 0 success, 2 bad configuration or command line,
// 3 a run that failed (an unwritable output folder, a bed that would not settle, a bad bed file,
// a missing or damaged checkpoint, a numerical fault), 130 / 143 a run stopped by SIGINT / SIGTERM
// after writing a final checkpoint (128 + the signal's number, as a shell reports a killed job):
// `ripples resume DIR` continues it.
#include <CLI/CLI.hpp>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <exception>
#include <fmt/format.h>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <optional>

#include "ripples/analysis/bed_analysis.hpp"
#include "ripples/config/config.hpp"
#include "ripples/config/toml_file.hpp"
#include "ripples/fluid/wind.hpp"
#include "ripples/io/run_output.hpp"
#include "ripples/io/h5.hpp"
#include "ripples/sim/dispersion.hpp"
#include "ripples/sim/run.hpp"
#include "ripples/sim/sweep.hpp"
#include "ripples/sim/threshold.hpp"
#include "ripples/version.hpp"

using namespace ripples;

namespace {

Config load(const std::string& file) { return file.empty() ? Config{} : load_config_file(file); }

std::string self_executable(const char* argv0) {
  std::error_code ec;
  const auto p = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::string(argv0) : p.string();
}

// Sweeps end with exit 3 when a run failed (the others are kept and summarised).
int report(const SweepOutcome& o, const std::string& dir) {
  fmt::print("sweep: {} run, {} already finished, {} failed; summary in {}/summary.csv and summary.h5\n", o.ran,
             o.skipped, o.failed, dir);
  for (const auto& f : o.failures) fmt::print(stderr, "ripples: run failed: {}\n", f);
  return o.failed > 0 ? 3 : 0;
}

std::string read_case(const std::string& case_file, std::string& origin, std::string& base_dir) {
  origin = "the built-in case";
  base_dir = ".";
  if (case_file.empty()) return "";
  origin = case_file;
  const auto parent = std::filesystem::path(case_file).parent_path();
  base_dir = parent.empty() ? "." : parent.string();
  return read_text_file(case_file, "case file ");
}

// The wavelength that emerged in a run from a flat bed (`--flat-bed DIR`): the mode of largest mean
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

// Sine beds of several modes at one wind; sigma(k) from each run's followed mode, fitted by
// sigma = a phi_b k - b q_s k^2 with phi_b and q_s the means of the runs' own measurements.
int run_dispersion(const std::string& case_file, const std::string& dir, const std::vector<int>& modes,
                   double amplitude, std::optional<double> duration, std::size_t jobs, const std::string& flat_bed,
                   const std::vector<std::uint64_t>& seeds, const std::vector<std::string>& with, bool fit_only,
                   const char* argv0) {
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
  const int code = fit_only ? 0 : report(run_sweep(plan, self_executable(argv0)), dir);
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
  std::string text_out = dispersion_toml(fit, pts, phib, qs, speeds, &other);
  if (!with.empty()) {
    // Paths relative to this folder, so that the folders can be moved together.
    text_out += "\n# Runs of other folders at the same wind fitted with this folder's (--with): each folder\n"
                "# relative to this one, with the number of its runs taken.\n[with]\nfolders = [";
    for (std::size_t i = 0; i < with.size(); ++i) {
      const std::string rel = relative_to(with[i], dir);
      text_out += fmt::format("{}\"{}\"", i ? ", " : "", rel);
    }
    text_out += "]\nruns = [";
    for (std::size_t i = 0; i < with_runs.size(); ++i) text_out += fmt::format("{}{}", i ? ", " : "", with_runs[i]);
    text_out += fmt::format("]\nown_runs = {}\n", own);
  }
  // Each run behind the points, so that a bed's own values need no run.h5 (whose summary holds the
  // estimate of the binary that ran it).
  text_out += "\n# The runs behind the points: each run's folder (relative to this one), k, and its growth rate\n"
              "# and speed as [value, fit error, roughness floor]; a point is the mean of its k's runs.\n";
  for (std::size_t i = 0; i < m.sigma.size(); ++i) {
    const GrowthPoint &g = m.sigma[i], &v = m.speed[i];
    text_out += fmt::format("\n[[run]]\npath = \"{}\"\nk = {:.10g}\nsigma = [{:.10g}, {:.6g}, {:.6g}]\nspeed = [{:.10g}, "
                            "{:.6g}, {:.6g}]\n",
                            relative_to(m.dirs[i], dir),
                            g.k, g.sigma, g.fit_error, g.floor, v.sigma, v.fit_error, v.floor);
  }
  std::optional<Emerged> em;
  if (!flat_bed.empty()) {
    em = emerged_wavelength(flat_bed);
    // The emerged wavelength is known to the spacing of the box's modes: L/m within L/(m +- 1/2).
    const real lo = em->length / (static_cast<real>(em->mode.m) + 0.5), hi = em->length / (static_cast<real>(em->mode.m) - 0.5);
    text_out += fmt::format(
        "\n# The pattern that emerged from a flat bed (--flat-bed): the mode of largest mean power of\n"
        "# Z(x, t) - Z(x, 0) over the run's last tenth; its wavelength is known to the mode spacing.\n"
        "[flat_bed]\nrun = \"{}\"\ntime = [{:.6g}, {:.6g}]\nprofiles = {}\nmode = {}\nwavelength = {:.6g}\n"
        "wavelength_range = [{:.6g}, {:.6g}]\namplitude = {:.6g}\n"
        "# its power over the mean of the modes around it, and the probability that the largest of the\n"
        "# box's modes stands out so far by chance (an upper bound; nan: too few modes around it)\n"
        "power_ratio = {:.6g}\nfalse_alarm = {:.6g}\n",
        flat_bed, em->t0, em->t1, em->profiles, em->mode.m, em->mode.wavelength, lo, hi, em->mode.amplitude,
        em->significance.ratio, em->significance.false_alarm);
  }
  std::ofstream(path) << text_out;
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

int run_threshold(const std::string& case_file, const std::string& dir, const std::vector<double>& u_stars,
                  std::optional<double> duration, std::size_t jobs, std::optional<double> spin_up,
                  double spin_up_duration, const char* argv0) {
  std::string origin, base_dir;
  const std::string text = read_case(case_file, origin, base_dir);
  std::vector<std::pair<std::string, std::string>> fixed = {{"wind.shields", "0"}, {"wind.u_star_over_threshold", "0"}};
  if (duration) fixed.emplace_back("time.duration", fmt::format("{:.17g}", *duration));
  if (u_stars.size() < 2) throw ConfigError("threshold: give at least two values of --u-star");
  if (spin_up) {
    // One run at the spin-up wind; every run then starts from its final state, in transport, so
    // that u_* below the static threshold (where a bed at rest never moves) still measure q_s.
    std::vector<std::pair<std::string, std::string>> spin = {
        {"wind.shields", "0"}, {"wind.u_star_over_threshold", "0"}, {"time.duration", fmt::format("{:.17g}", spin_up_duration)},
};
    SweepPlan sp = make_sweep(text, origin, base_dir, spin, {{"wind.u_star", {fmt::format("{:.17g}", *spin_up)}}},
                              (std::filesystem::path(dir) / "spin-up").string());
    const std::string bed = (std::filesystem::path(sp.dir) / sp.runs[0].name / "final_bed.h5").string();
    if (!std::filesystem::exists(bed)) {
      const SweepOutcome o = run_sweep(sp, self_executable(argv0));
      if (o.failed > 0) throw std::runtime_error("threshold: the spin-up run failed: " + o.failures[0]);
    }
    fixed.emplace_back("bed.source", "\"file\"");
    fixed.emplace_back("bed.file", fmt::format("\"{}\"", std::filesystem::absolute(bed).string()));
  }
  std::vector<std::string> values;
  for (double u : u_stars) values.push_back(fmt::format("{:.17g}", u));
  SweepPlan plan = make_sweep(text, origin, base_dir, fixed, {{"wind.u_star", values}}, dir);
  plan.jobs = jobs;
  const WindConfig& w = plan.runs.front().config.wind;
  const SweepOutcome o = run_sweep(plan, self_executable(argv0));
  const int code = report(o, dir);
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


}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"ripples: discrete-element simulation of wind-blown sand (Duran, Claudin & Andreotti 2014)"};
  app.set_version_flag("--version", fmt::format("ripples {} ({})", version, git_hash));
  app.require_subcommand(1);

  std::string run_file, run_dir, config_file, bed_cfg_file, bed_out;
  std::optional<double> run_duration;
  auto* run = app.add_subcommand("run", "run a case (the built-in default case without a file)");
  run->add_option("case", run_file, "case file (TOML)");
  run->add_option("-o,--output", run_dir, "output folder (overrides output.dir)");
  run->add_option("--duration", run_duration, "simulated time [sqrt(d/g)] (overrides time.duration)");

  std::string resume_dir;
  std::optional<double> resume_duration;
  auto* resume = app.add_subcommand("resume", "continue a run from DIR/checkpoint.h5 (docs/restart.md)");
  resume->add_option("dir", resume_dir, "the run's output folder")->required();
  resume->add_option("--duration", resume_duration,
                     "new time.duration [sqrt(d/g)]: the total simulated time from the start of the run, to extend it");

  auto* config = app.add_subcommand("config", "print the full effective configuration as TOML");
  config->add_option("case", config_file, "case file (TOML); the default case without one");

  auto* bed = app.add_subcommand("bed", "build the bed of a case and save it (for bed.source = \"file\")");
  bed->add_option("case", bed_cfg_file, "case file (TOML)");
  bed->add_option("-o,--output", bed_out, "bed file to write (HDF5)")->required();

  std::string sweep_file, sweep_dir;
  std::size_t sweep_jobs = 0;
  auto* sweep = app.add_subcommand("sweep", "run a sweep of cases in parallel (resumable), with a summary table");
  sweep->add_option("file", sweep_file, "sweep file (TOML: case, set, grid, run; docs/sweeps.md)")->required();
  sweep->add_option("-o,--output", sweep_dir, "output folder of the sweep")->required();
  sweep->add_option("-j,--jobs", sweep_jobs, "runs at once (default: the sweep file's jobs, else the cores)");

  std::string th_case, th_dir;
  std::vector<double> th_u;
  std::optional<double> th_duration;
  std::size_t th_jobs = 0;
  std::string dis_case, dis_dir;
  std::vector<int> dis_modes;
  double dis_amp = 2;
  std::optional<double> dis_duration;
  std::size_t dis_jobs = 0;
  auto* dispersion = app.add_subcommand("dispersion", "growth rates of sine beds of several modes, fit of sigma(k)");
  dispersion->add_option("case", dis_case, "case file (TOML); the built-in case without one");
  dispersion->add_option("-o,--output", dis_dir, "output folder (runs, summary, dispersion.toml)")->required();
  dispersion->add_option("--modes", dis_modes, "mode numbers m (k = 2 pi m / L), e.g. --modes 2 3 4 6")->required();
  dispersion->add_option("--amplitude", dis_amp, "amplitude of the sine beds [d]")->capture_default_str();
  dispersion->add_option("--duration", dis_duration, "simulated time of each run [sqrt(d/g)]");
  dispersion->add_option("-j,--jobs", dis_jobs, "runs at once (default: the cores)");
  std::string dis_flat;
  std::vector<std::uint64_t> dis_seeds;
  dispersion->add_option("--seeds", dis_seeds,
                         "bed.seed values: every mode on as many beds, sigma their mean with their scatter (default: "
                         "the case's one bed)");
  dispersion->add_option("--flat-bed", dis_flat,
                         "a run from a flat bed at the same wind (its folder): compare the wavelength that emerged in it "
                         "with the most unstable one")
      ->check(CLI::ExistingDirectory);
  std::vector<std::string> dis_with;
  dispersion->add_option("--with", dis_with,
                         "other `ripples dispersion` folders at the same wind (another box, other beds): their finished "
                         "runs join this sweep's in the fit (then fewer than three --modes will do)")
      ->check(CLI::ExistingDirectory);
  bool dis_fit_only = false;
  dispersion->add_flag("--fit-only", dis_fit_only,
                       "run nothing: fit the runs of DIR already finished (the same --modes and --seeds as the sweep)");

  auto* threshold = app.add_subcommand("threshold", "measure u_th: runs at several u_*, fit of q_s(u_*)");
  threshold->add_option("case", th_case, "case file (TOML); the built-in case without one");
  threshold->add_option("-o,--output", th_dir, "output folder (runs, summary, threshold.toml)")->required();
  threshold->add_option("--u-star", th_u, "shear velocities [sqrt(g d)], e.g. --u-star 3 4 5 6")->required();
  threshold->add_option("--duration", th_duration, "simulated time of each run [sqrt(d/g)]");
  threshold->add_option("-j,--jobs", th_jobs, "runs at once (default: the cores)");
  std::optional<double> th_spin;
  double th_spin_time = 40;
  threshold->add_option("--spin-up", th_spin,
                        "first blow the bed at this u_* [sqrt(g d)] and start every run from its final state, in "
                        "transport (needed below the static threshold)");
  threshold->add_option("--spin-up-duration", th_spin_time, "simulated time of the spin-up run [sqrt(d/g)]")->capture_default_str();

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }

  try {
    if (*config) {
      std::fputs(to_toml(load(config_file)).c_str(), stdout);
      if (std::fflush(stdout) != 0 || std::ferror(stdout)) {
        fmt::print(stderr, "ripples: error: cannot write the configuration to stdout: {}\n", std::strerror(errno));
        return 3;
      }
      return 0;
    }
    if (*sweep) {
      SweepPlan plan = load_sweep(sweep_file, sweep_dir);
      if (sweep_jobs > 0) plan.jobs = sweep_jobs;
      return report(run_sweep(plan, self_executable(argv[0])), sweep_dir);
    }
    if (*dispersion)
      return run_dispersion(dis_case, dis_dir, dis_modes, dis_amp, dis_duration, dis_jobs, dis_flat, dis_seeds, dis_with,
                            dis_fit_only, argv[0]);
    if (*threshold) return run_threshold(th_case, th_dir, th_u, th_duration, th_jobs, th_spin, th_spin_time, argv[0]);
    if (*bed) {
      const std::size_t n = make_bed(load(bed_cfg_file), bed_out);
      fmt::print("wrote {} ({} grains)\n", bed_out, n);
      return 0;
    }
    RunResult r;
    if (*resume) {
      r = resume_case(resume_dir, resume_duration);
    } else {
      Config cfg = load(run_file);
      if (!run_dir.empty()) cfg.output.dir = run_dir;
      if (run_duration) cfg.time.duration = *run_duration;
      validate(cfg);
      r = run_case(cfg);
    }
    if (r.stopped_by_signal) {
      fmt::print("stopped at t = {:.3f} sqrt(d/g) (step {}) by signal {}; checkpoint in {}/checkpoint.h5: continue with "
                 "`ripples resume {}`\n", r.sim_time, r.steps, r.stopped_by_signal, r.dir, r.dir);
      return 128 + r.stopped_by_signal;
    }
    fmt::print("done: {} steps to t = {:.3f} sqrt(d/g) in {:.1f} s\nresults in {}/: run.h5 (time series, snapshots), "
               "run.xdmf (open in ParaView), bed.h5 (initial bed), config.toml (effective configuration), checkpoint.h5 "
               "(the state at the end: `ripples resume {}/ --duration T` extends the run)\n",
               r.steps, r.sim_time, r.wall_seconds, r.dir, r.dir);
    return 0;
  } catch (const ConfigError& e) {
    fmt::print(stderr, "ripples: configuration error: {}\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    fmt::print(stderr, "ripples: error: {}\n", e.what());
    return 3;
  }
}
