// The parts of the module ripples._ripples, one file each (python/src/).
#pragma once

#include <pybind11/pybind11.h>

namespace ripples::python {

void bind_config(pybind11::module_& m);    // config.cpp: parse, validate, print; dict -> TOML
void bind_runs(pybind11::module_& m);      // runs.cpp: run, resume, Session; sweep, threshold, dispersion
void bind_analysis(pybind11::module_& m);  // analysis.cpp: statistics, threshold and dispersion fits

}  // namespace ripples::python
