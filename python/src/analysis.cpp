// The analysis functions from Python, on numpy arrays: the same code `ripples run` and the studies
// use for steady states, error bars, the threshold fit and the dispersion fits
// (analysis/statistics, threshold_fit, dispersion_fit). Results come back as dicts.
#include <span>
#include <vector>

#include <fmt/format.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "ripples/analysis/dispersion_fit.hpp"
#include "ripples/analysis/statistics.hpp"
#include "ripples/analysis/threshold_fit.hpp"

namespace py = pybind11;

namespace ripples::python {

namespace {

// A 1-D array of doubles (converted and made contiguous by pybind11 if need be).
using Array = py::array_t<real, py::array::c_style | py::array::forcecast>;

std::span<const real> span_of(const Array& a, const char* name) {
  if (a.ndim() != 1) throw py::value_error(fmt::format("{}: a 1-D array is needed, not {} dimensions", name, a.ndim()));
  return {a.data(), static_cast<std::size_t>(a.shape(0))};
}

std::span<const real> series_of(const Array& a, const char* name, std::size_t at_least) {
  const auto s = span_of(a, name);
  if (s.size() < at_least)
    throw py::value_error(fmt::format("{}: at least {} values are needed, not {}", name, at_least, s.size()));
  return s;
}

py::dict mean_error_dict(const MeanError& m) {
  py::dict d;
  d["mean"] = m.mean;
  d["error"] = m.error;
  d["n"] = m.n;
  return d;
}

MeanError mean_error_of(const py::handle& v, const char* name) {
  if (py::isinstance<py::dict>(v)) {
    const auto d = py::reinterpret_borrow<py::dict>(v);
    return {d["mean"].cast<real>(), d["error"].cast<real>(), 0};
  }
  const auto t = v.cast<std::vector<real>>();
  if (t.size() != 2) throw py::value_error(fmt::format("{}: (value, error) or {{'mean': .., 'error': ..}}", name));
  return {t[0], t[1], 0};
}

std::vector<GrowthPoint> growth_points(const Array& k, const Array& sigma, const Array& error) {
  const auto ks = span_of(k, "k"), ss = span_of(sigma, "sigma"), es = span_of(error, "sigma_error");
  if (ks.size() != ss.size() || ks.size() != es.size())
    throw py::value_error(fmt::format("k, sigma and sigma_error have {}, {} and {} values: one each per point",
                                      ks.size(), ss.size(), es.size()));
  std::vector<GrowthPoint> p(ks.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    p[i].k = ks[i];
    p[i].sigma = ss[i];
    p[i].sigma_error = es[i];
  }
  return p;
}

}  // namespace

void bind_analysis(py::module_& m) {
  m.def("mean_with_error", [](const Array& v) { return mean_error_dict(mean_with_error(series_of(v, "values", 1))); },
        py::arg("values"), "Mean of independent values and its standard error sd/sqrt(n) (infinite for n < 2).");
  m.def(
      "blocked_mean",
      [](const Array& v, std::size_t min_blocks) {
        const BlockedError b = blocked_mean(series_of(v, "series", 2), min_blocks);
        py::dict d = mean_error_dict(b.value);
        d["blocks"] = b.blocks;
        d["naive_error"] = b.naive_error;
        return d;
      },
      py::arg("series"), py::arg("min_blocks") = 16,
      "Mean of a correlated series with its error by repeated blocking (Flyvbjerg & Petersen).");
  m.def("correlation_time", [](const Array& v) { return integrated_correlation_time(series_of(v, "series", 2)); },
        py::arg("series"), "Integrated autocorrelation time of a series, in samples (>= 1).");
  m.def(
      "steady_state",
      [](const Array& v, std::size_t batch) {
        if (batch == 0) throw py::value_error("batch: at least 1");
        const SteadyState s = mser_steady_state(series_of(v, "series", 2 * batch), batch);
        py::dict d;
        d["start"] = s.start;
        d["steady"] = s.steady;
        return d;
      },
      py::arg("series"), py::arg("batch") = 5,
      "Start of the steady state by MSER over batch means: {'start': first index, 'steady': bool}.");
  m.def(
      "drift_test",
      [](const Array& v) {
        const Drift r = drift_test(series_of(v, "series", 1));
        py::dict d;
        d["change"] = r.change;
        d["change_error"] = r.change_error;
        d["t"] = r.t;
        d["eta"] = r.eta;
        d["correlation"] = r.correlation;
        d["drifting"] = r.drifting;
        d["tested"] = r.tested;
        return d;
      },
      py::arg("series"), "Trend and von Neumann tests of a series that should be steady (1 % level each).");
  m.def(
      "fit_line",
      [](const Array& x, const Array& y, std::optional<Array> sigma) {
        const auto xs = span_of(x, "x"), ys = span_of(y, "y");
        if (xs.size() != ys.size() || xs.size() < 2)
          throw py::value_error(fmt::format("x and y: as many values each, at least 2 (have {} and {})", xs.size(), ys.size()));
        std::span<const real> ss;
        if (sigma) {
          ss = span_of(*sigma, "sigma");
          if (ss.size() != xs.size()) throw py::value_error("sigma: one value per point");
        }
        const LineFit f = fit_line(xs, ys, ss);
        py::dict d;
        d["intercept"] = f.a;
        d["slope"] = f.b;
        d["var_intercept"] = f.var_a;
        d["var_slope"] = f.var_b;
        d["cov"] = f.cov_ab;
        d["chi2"] = f.chi2;
        d["r2"] = f.r2;
        d["n"] = f.n;
        return d;
      },
      py::arg("x"), py::arg("y"), py::arg("sigma") = py::none(),
      "Least-squares line y = intercept + slope x (weights 1/sigma^2 with sigma).");
  m.def(
      "fit_threshold",
      [](const Array& u, const Array& q, const Array& q_err) {
        const auto us = span_of(u, "u_star"), qs = span_of(q, "q_s"), es = span_of(q_err, "q_s_error");
        if (us.size() != qs.size() || us.size() != es.size())
          throw py::value_error("u_star, q_s and q_s_error: one value each per run");
        std::vector<ThresholdPoint> p(us.size());
        for (std::size_t i = 0; i < p.size(); ++i) p[i] = {us[i], qs[i], es[i], true, false, ""};
        ThresholdFit f;
        try {
          f = fit_threshold(std::move(p));
        } catch (const std::invalid_argument& e) {
          throw py::value_error(e.what());
        }
        py::dict d;
        d["u_threshold"] = py::make_tuple(f.u_threshold, f.u_threshold_error);
        d["prefactor"] = py::make_tuple(f.prefactor, f.prefactor_error);
        d["chi2"] = f.chi2;
        d["dof"] = f.dof;
        d["r2"] = f.r2;
        py::list pts;
        for (const ThresholdPoint& t : f.points) {
          py::dict pd;
          pd["u_star"] = t.u_star;
          pd["q_s"] = t.q_s;
          pd["q_s_error"] = t.q_s_error;
          pd["used"] = t.used;
          pd["why"] = t.why;
          pts.append(pd);
        }
        d["points"] = pts;
        return d;
      },
      py::arg("u_star"), py::arg("q_s"), py::arg("q_s_error"),
      "The fit q_s = A (u_* - u_th)^2 of `ripples threshold`: u_threshold and prefactor as (value, error).");
  m.def(
      "fit_dispersion",
      [](const Array& k, const Array& sigma, const Array& error, const py::object& erosion_rate, const py::object& q_s) {
        const auto pts = growth_points(k, sigma, error);
        if (pts.size() < 2) throw py::value_error("fit_dispersion: at least 2 points");
        const DispersionFit f = fit_dispersion(pts, mean_error_of(erosion_rate, "erosion_rate"), mean_error_of(q_s, "q_s"));
        py::dict d;
        d["a"] = mean_error_dict(f.a);
        d["b"] = mean_error_dict(f.b);
        d["alpha"] = f.alpha;
        d["beta"] = f.beta;
        d["k_max"] = mean_error_dict(f.k_max);
        d["lambda_max"] = mean_error_dict(f.lambda_max);
        d["has_maximum"] = f.has_maximum;
        d["chi2"] = f.chi2;
        d["dof"] = f.dof;
        d["error_scale"] = f.error_scale;
        return d;
      },
      py::arg("k"), py::arg("sigma"), py::arg("sigma_error"), py::arg("erosion_rate"), py::arg("q_s"),
      "The paper's form sigma = a phi_b k - b q_s k^2; erosion_rate (phi_b) and q_s as (value, error).");
  m.def(
      "fit_k2_k4",
      [](const Array& k, const Array& sigma, const Array& error) {
        const auto pts = growth_points(k, sigma, error);
        if (pts.size() < 2) throw py::value_error("fit_k2_k4: at least 2 points");
        const K2K4Fit f = fit_k2_k4(pts);
        py::dict d;
        d["A"] = mean_error_dict(f.A);
        d["B"] = mean_error_dict(f.B);
        d["k_max"] = mean_error_dict(f.k_max);
        d["lambda_max"] = mean_error_dict(f.lambda_max);
        d["has_maximum"] = f.has_maximum;
        d["chi2"] = f.chi2;
        d["dof"] = f.dof;
        return d;
      },
      py::arg("k"), py::arg("sigma"), py::arg("sigma_error"), "The other form, sigma = A k^2 - B k^4.");
}

}  // namespace ripples::python
