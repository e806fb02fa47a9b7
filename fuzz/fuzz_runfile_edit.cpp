// libFuzzer target behind the seal: `ripples resume` of a run folder whose run.h5 was edited
// (valid HDF5, wrong content; fuzz/resume_edits.hpp). resume_case must finish or throw
// IoError, ConfigError or NumericalFault.
#include "resume_edits.hpp"

RIPPLES_RESUME_FUZZ_TARGET("run.h5")
