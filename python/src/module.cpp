// ripples._ripples: the compiled part of the Python package (python/ripples/). The configuration
// (parse, validate, print), the runs (run, resume, step-by-step sessions), the studies (sweep,
// threshold, dispersion) and the analysis functions, each a thin layer over the C++ library; the
// Python modules beside it give them their Python shape (Case, Run, progress bars, Ctrl-C).
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "ripples/config/config.hpp"
#include "ripples/io/run_output.hpp"
#include "ripples/run/faults.hpp"
#include "ripples/version.hpp"

namespace py = pybind11;

PYBIND11_MODULE(_ripples, m) {
  m.doc() = "ripples: discrete-element simulation of wind-blown sand (compiled part)";
  m.attr("version") = ripples::version;
  m.attr("git_hash") = ripples::git_hash;
  // The errors, as the command line's exit codes tell them apart: a bad configuration (2), a file
  // that cannot be read or written (3), a numerical fault in a run (3).
  auto config_error = py::register_exception<ripples::ConfigError>(m, "ConfigError", PyExc_ValueError);
  config_error.doc() = "A bad configuration: the message names the key, the value and what is allowed.";
  py::register_exception<ripples::IoError>(m, "IoError", PyExc_OSError);
  py::register_exception<ripples::NumericalFault>(m, "NumericalFault", PyExc_RuntimeError);
  ripples::python::bind_config(m);
  ripples::python::bind_runs(m);
  ripples::python::bind_analysis(m);
}
