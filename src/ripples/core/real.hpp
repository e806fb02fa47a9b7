// The floating type and the host/device qualifier used by every physics header.
#pragma once

#if defined(__CUDACC__)
#define RIPPLES_HD __host__ __device__
#else
#define RIPPLES_HD
#endif

namespace ripples {
// One alias for the floating type (STYLE.md). Double until float is shown to keep every physics
// test passing (issue 6).
using real = double;

// Below this many grains the threaded loops run serially: a thread team costs more than it saves,
// and on a loaded machine spinning threads slow small runs (and the test suite) down many times.
inline constexpr long kParallelMinGrains = 10000;
}  // namespace ripples
