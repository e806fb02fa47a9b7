// Runs from Python: `ripples run` and `ripples resume` in-process (with a progress callback and
// the command line's Ctrl-C: a final checkpoint, then the caller is told), a step-by-step Session
// over RunSession (run/run.hpp) whose grains and wind come out as numpy arrays, and the studies
// (sweep, threshold, dispersion), which start the `ripples` executable for each run as the
// command line does.
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <optional>

#include <fmt/format.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "ripples/analysis/transport.hpp"
#include "ripples/engine/simulation.hpp"
#include "ripples/io/run_output.hpp"
#include "ripples/run/run.hpp"
#include "ripples/studies/dispersion_study.hpp"
#include "ripples/studies/sweep.hpp"
#include "ripples/studies/threshold_study.hpp"

namespace py = pybind11;

namespace ripples::python {

namespace {

using Clock = std::chrono::steady_clock;

// Thrown through the run when the Python callback raised; the Python error is kept and raised
// again once the run has let go (its last checkpoint is kept).
struct CallbackFailed : std::runtime_error {
  CallbackFailed() : std::runtime_error("the progress callback raised an exception") {}
};

// The progress callback: called from the run's thread (the main thread, between two steps) at
// most every `interval` seconds of wall time, with the GIL taken for the call only.
struct Progress {
  py::object callback;  // None: no calls
  double interval = 1;
  Clock::time_point start = Clock::now(), last = Clock::now();
  std::optional<py::error_already_set> error;

  void call(const Simulation& sim, real duration, std::uint64_t last_step, bool force) {
    const auto now = Clock::now();
    if (!force && std::chrono::duration<double>(now - last).count() < interval) return;
    last = now;
    py::gil_scoped_acquire gil;
    if (callback.is_none()) return;
    py::dict info;
    info["time"] = sim.time();
    info["duration"] = duration;
    info["step"] = sim.step_count();
    info["last_step"] = last_step;
    info["wall"] = std::chrono::duration<double>(now - start).count();
    if (const Wind* w = sim.wind()) {
      info["q_s"] = sediment_flux(sim.grains(), sim.params().box.lx, w->phi_b());
      info["u_star"] = w->current_u_star();
    }
    try {
      callback(info);
    } catch (py::error_already_set& e) {
      error.emplace(std::move(e));
      throw CallbackFailed();
    }
  }

  // While a bed settles: Ctrl-C (Python's own handler is in place until the run's first step)
  // raises KeyboardInterrupt through the run.
  void check_interrupt() {
    py::gil_scoped_acquire gil;
    if (PyErr_CheckSignals() != 0) {
      error.emplace();  // fetches the KeyboardInterrupt
      throw CallbackFailed();
    }
  }

  // After the run let go of the C++ side (GIL held): the callback's exception, if it raised.
  void rethrow() {
    if (error) {
      py::error_already_set e = std::move(*error);
      error.reset();
      throw e;
    }
  }
};

// The hooks of a run that reports to `progress` (which outlives the run). The clock is read every
// 64 steps only (a step of a small case takes microseconds).
RunHooks hooks_for(Progress* progress, bool progress_lines, const real* duration, const std::uint64_t* last_step) {
  RunHooks h;
  h.progress_lines = progress_lines;
  h.after_step = [progress, duration, last_step](Simulation& sim) {
    if ((sim.step_count() & 63) == 0) progress->call(sim, *duration, *last_step, false);
  };
  h.while_settling = [progress] { progress->check_interrupt(); };
  return h;
}

py::dict result_dict(const RunResult& r) {
  py::dict d;
  d["dir"] = r.dir;
  d["run_file"] = r.run_file;
  d["bed_file"] = r.bed_file;
  d["steps"] = r.steps;
  d["time"] = r.sim_time;
  d["wall_seconds"] = r.wall_seconds;
  d["stopped_by_signal"] = r.stopped_by_signal;
  d["checkpoints"] = r.checkpoints;
  d["max_overlap"] = r.max_overlap;
  return d;
}

template <class T>
py::array_t<T> array_copy(const std::vector<T>& v) {
  py::array_t<T> a(static_cast<py::ssize_t>(v.size()));
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}

// A step-by-step run. Member order: the progress state outlives the session whose hook points to it.
struct Session {
  Progress progress;
  real duration = 0;
  std::uint64_t last_step = 0;
  bool progress_lines = true;
  std::unique_ptr<RunSession> run;

  RunHooks hooks() { return hooks_for(&progress, progress_lines, &duration, &last_step); }
  void started() {
    duration = run->config().time.duration;
    last_step = run->last_step();
  }
  const Simulation& sim() const { return run->simulation(); }
};

// A Session whose progress goes to callback; its run is made by make_run (start or resume) with
// the GIL released.
template <class MakeRun>
std::unique_ptr<Session> new_session(py::object callback, double interval, bool lines, MakeRun make_run) {
  auto s = std::make_unique<Session>();
  s->progress.callback = std::move(callback);
  s->progress.interval = interval;
  s->progress_lines = lines;
  try {
    py::gil_scoped_release nogil;
    s->run = make_run(s->hooks());
  } catch (const CallbackFailed&) {
    s->progress.rethrow();
  }
  s->started();
  return s;
}

std::unique_ptr<Session> start_session(const Config& cfg, py::object callback, double interval, bool lines) {
  return new_session(std::move(callback), interval, lines,
                     [&](const RunHooks& h) { return RunSession::start(cfg, h); });
}

std::unique_ptr<Session> resume_session(const std::string& dir, std::optional<real> duration, py::object callback,
                                        double interval, bool lines) {
  return new_session(std::move(callback), interval, lines,
                     [&](const RunHooks& h) { return RunSession::resume(dir, duration, h); });
}

int advance(Session& s, std::uint64_t step) {
  if (s.run->finished()) throw std::runtime_error("the run is finished: nothing more to advance");
  int signal = 0;
  try {
    py::gil_scoped_release nogil;
    signal = s.run->advance(step);
    s.progress.call(s.sim(), s.duration, s.last_step, true);
  } catch (const CallbackFailed&) {
    s.progress.rethrow();
  }
  return signal;
}

py::dict finish(Session& s) {
  if (s.run->finished()) throw std::runtime_error("the run is finished already");
  RunResult r;
  {
    py::gil_scoped_release nogil;
    r = s.run->finish();
  }
  return result_dict(r);
}

// `ripples run` and `ripples resume`: to the last step, then the end.
py::dict run_to_end(Session& s) {
  advance(s, s.last_step);
  return finish(s);
}

// The executable the studies start for each run: $RIPPLES_EXECUTABLE, else the one built beside
// this module.
std::string executable() {
  const char* env = std::getenv("RIPPLES_EXECUTABLE");
  const std::string path = env && *env ? env : RIPPLES_EXECUTABLE_PATH;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw IoError(fmt::format("the ripples executable '{}' (the runs of sweeps and studies) is missing: build it "
                              "(`make build`), or name it with the environment variable RIPPLES_EXECUTABLE", path));
  return path;
}

}  // namespace

void bind_runs(py::module_& m) {
  m.def(
      "run",
      [](const Config& cfg, py::object callback, double interval, bool lines) {
        validate(cfg);
        return run_to_end(*start_session(cfg, std::move(callback), interval, lines));
      },
      py::arg("config"), py::arg("callback") = py::none(), py::arg("interval") = 1.0, py::arg("progress_lines") = true,
      "`ripples run` in this process: the run's files in config's output.dir; callback(info) every `interval` s of "
      "wall time. Returns the run's result (dict).");
  m.def(
      "resume",
      [](const std::string& dir, std::optional<real> duration, py::object callback, double interval, bool lines) {
        return run_to_end(*resume_session(dir, duration, std::move(callback), interval, lines));
      },
      py::arg("dir"), py::arg("duration") = py::none(), py::arg("callback") = py::none(), py::arg("interval") = 1.0,
      py::arg("progress_lines") = true, "`ripples resume DIR [--duration T]` in this process.");

  py::class_<Session>(m, "Session", "A run stepped by its caller (RunSession).")
      .def_static(
          "start",
          [](const Config& cfg, py::object callback, double interval, bool lines) {
            validate(cfg);
            return start_session(cfg, std::move(callback), interval, lines);
          },
          py::arg("config"), py::arg("callback") = py::none(), py::arg("interval") = 1.0,
          py::arg("progress_lines") = true)
      .def_static("resume", &resume_session, py::arg("dir"), py::arg("duration") = py::none(),
                  py::arg("callback") = py::none(), py::arg("interval") = 1.0, py::arg("progress_lines") = true)
      .def("advance", &advance, py::arg("step"),
           "Steps to `step` (at most last_step) or to Ctrl-C; returns the signal that stopped it (0: none).")
      .def("set_callback", [](Session& s, py::object cb, double interval) {
             s.progress.callback = std::move(cb);
             s.progress.interval = interval;
           }, py::arg("callback"), py::arg("interval") = 1.0)
      .def("finish", &finish)
      .def_property_readonly("finished", [](const Session& s) { return s.run->finished(); })
      .def_property_readonly("time", [](const Session& s) { return s.sim().time(); })
      .def_property_readonly("step", [](const Session& s) { return s.sim().step_count(); })
      .def_property_readonly("last_step", [](const Session& s) { return s.last_step; })
      .def_property_readonly("dt", [](const Session& s) { return s.sim().params().dt; })
      .def_property_readonly("duration", [](const Session& s) { return s.duration; })
      .def_property_readonly("dir", [](const Session& s) { return s.run->config().output.dir; })
      .def_property_readonly("config", [](const Session& s) { return s.run->config(); })
      .def("grains",
           [](const Session& s) {
             const Grains& g = s.sim().grains();
             py::dict d;
             d["id"] = array_copy(g.id);
             d["x"] = array_copy(g.x);
             d["z"] = array_copy(g.z);
             d["vx"] = array_copy(g.vx);
             d["vz"] = array_copy(g.vz);
             d["omega"] = array_copy(g.omega);
             std::vector<real> diameter(g.size());
             std::vector<std::uint8_t> fixed(g.size()), held(g.size());
             for (std::size_t i = 0; i < g.size(); ++i) {
               diameter[i] = 2 * g.radius[i];
               fixed[i] = g.fixed[i];
               held[i] = !g.fixed[i] && g.inv_mass[i] == 0;
             }
             d["diameter"] = array_copy(diameter);
             d["fixed"] = array_copy(fixed).attr("astype")("bool");
             d["held"] = array_copy(held).attr("astype")("bool");
             return d;
           },
           "The grains now, copies: id, x, z, vx, vz, omega, diameter, fixed, held (by the quiescent bed).")
      .def("wind",
           [](const Session& s) -> py::object {
             const Wind* w = s.sim().wind();
             if (!w) return py::none();
             py::dict d;
             d["z"] = array_copy(w->z());
             d["u"] = array_copy(w->u());
             d["mixing_length"] = array_copy(w->l());
             d["tau_p"] = array_copy(w->tau_p());
             d["tau_f"] = array_copy(w->tau_f());
             const std::vector<real>& bz = w->bed_elevation();
             std::vector<real> x(bz.size());
             for (std::size_t i = 0; i < x.size(); ++i) x[i] = (static_cast<real>(i) + 0.5) * w->column_width();
             d["bed_x"] = array_copy(x);
             d["bed_elevation"] = array_copy(bz);
             d["u_star"] = w->current_u_star();
             d["phi_b"] = w->phi_b();
             return d;
           },
           "The wind now (None without it), copies: the column's heights above the bed z, u, the mixing length, "
           "tau_p, tau_f; the bed elevation Z at bed_x; u_star and phi_b.")
      .def("q_s",
           [](const Session& s) -> py::object {
             const Wind* w = s.sim().wind();
             if (!w) return py::none();
             return py::float_(sediment_flux(s.sim().grains(), s.sim().params().box.lx, w->phi_b()));
           })
      .def("energy", [](const Session& s) {
        const Energy e = s.sim().energy();
        py::dict d;
        d["kinetic"] = e.kinetic;
        d["potential"] = e.potential;
        d["elastic"] = e.elastic;
        return d;
      });

  m.def("executable", &executable, "The ripples executable the studies start.");
  m.def(
      "sweep_file",
      [](const std::string& file, const std::string& dir, std::size_t jobs) {
        SweepPlan plan = load_sweep(file, dir);
        if (jobs > 0) plan.jobs = jobs;
        const std::string exe = executable();
        py::gil_scoped_release nogil;
        return run_sweep(plan, exe);
      },
      py::arg("file"), py::arg("dir"), py::arg("jobs") = 0);
  m.def(
      "sweep_grid",
      [](const std::string& base_toml, const std::string& base_dir,
         const std::vector<std::pair<std::string, std::string>>& fixed,
         const std::vector<std::pair<std::string, std::vector<std::string>>>& grid, const std::string& dir,
         std::size_t jobs) {
        SweepPlan plan = make_sweep(base_toml, "the case", base_dir, fixed, grid, dir);
        if (jobs > 0) plan.jobs = jobs;
        const std::string exe = executable();
        py::gil_scoped_release nogil;
        return run_sweep(plan, exe);
      },
      py::arg("base_toml"), py::arg("base_dir"), py::arg("fixed"), py::arg("grid"), py::arg("dir"),
      py::arg("jobs") = 0);
  py::class_<SweepOutcome>(m, "SweepOutcome")
      .def_readonly("ran", &SweepOutcome::ran)
      .def_readonly("skipped", &SweepOutcome::skipped)
      .def_readonly("failed", &SweepOutcome::failed)
      .def_readonly("failures", &SweepOutcome::failures);
  m.def(
      "threshold",
      [](const std::string& case_file, const std::string& dir, const std::vector<double>& u_stars,
         std::optional<double> duration, std::size_t jobs, std::optional<double> spin_up, double spin_up_duration) {
        const std::string exe = executable();
        py::gil_scoped_release nogil;
        return run_threshold(case_file, dir, u_stars, duration, jobs, spin_up, spin_up_duration, exe);
      },
      py::arg("case_file"), py::arg("dir"), py::arg("u_star"), py::arg("duration") = py::none(), py::arg("jobs") = 0,
      py::arg("spin_up") = py::none(), py::arg("spin_up_duration") = 40.0,
      "`ripples threshold`; returns its exit code (3: a run failed).");
  m.def(
      "dispersion",
      [](const std::string& case_file, const std::string& dir, const std::vector<int>& modes, double amplitude,
         std::optional<double> duration, std::size_t jobs, const std::string& flat_bed,
         const std::vector<std::uint64_t>& seeds, const std::vector<std::string>& with, bool fit_only) {
        const std::string exe = executable();
        py::gil_scoped_release nogil;
        return run_dispersion(case_file, dir, modes, amplitude, duration, jobs, flat_bed, seeds, with, fit_only, exe);
      },
      py::arg("case_file"), py::arg("dir"), py::arg("modes"), py::arg("amplitude") = 2.0,
      py::arg("duration") = py::none(), py::arg("jobs") = 0, py::arg("flat_bed") = "",
      py::arg("seeds") = std::vector<std::uint64_t>{}, py::arg("with_") = std::vector<std::string>{},
      py::arg("fit_only") = false, "`ripples dispersion`; returns its exit code (3: a run failed).");
}

}  // namespace ripples::python
