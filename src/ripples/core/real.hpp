// The floating type and the host/device qualifier used by every physics header.
#pragma once

#if defined(__CUDACC__)
#define RIPPLES_HD __host__ __device__
#else
#define RIPPLES_HD
#endif

namespace ripples {
// One alias for the floating type (STYLE.md). Double: float was measured and is not used
// (docs/performance.md, "Float against double"); -DRIPPLES_SINGLE_PRECISION=ON builds the float
// variant for that measurement only.
#ifdef RIPPLES_SINGLE_PRECISION
using real = float;
#else
using real = double;
#endif

// Below this many grains the threaded loops run serially: a thread team costs more than it saves,
// and on a loaded machine spinning threads slow small runs (and the test suite) down many times.
inline constexpr long kParallelMinGrains = 10000;
}  // namespace ripples
