// libFuzzer target behind the seal: `ripples resume` of a run folder whose checkpoint.h5 was edited
// (valid HDF5, wrong content, sealed again; fuzz/resume_edits.hpp). resume_case must finish or throw
// IoError, ConfigError or NumericalFault.
#include "resume_edits.hpp"

RIPPLES_RESUME_FUZZ_TARGET("checkpoint.h5")
