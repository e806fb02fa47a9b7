// The threading conventions of the step (OpenMP), in one place: how many threads a new team may
// have here, and the contiguous block of grains each thread of a team owns.
#pragma once

#include <cstddef>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "ripples/core/real.hpp"

namespace ripples {

// Threads a loop over n grains should use here: 1 below kParallelMinGrains, inside a parallel
// region (no nesting) or without OpenMP; else omp_get_max_threads().
inline int team_size_for(std::size_t n) {
#ifdef _OPENMP
  if (static_cast<long>(n) < kParallelMinGrains || omp_in_parallel()) return 1;
  return omp_get_max_threads();
#else
  (void)n;
  return 1;
#endif
}

// The grains [begin, end) of thread t of a team of `team` threads: one contiguous block each.
struct GrainBlock {
  std::size_t begin, end;
};
inline GrainBlock grain_block(std::size_t n, std::size_t t, std::size_t team) {
  return {n * t / team, n * (t + 1) / team};
}

// The calling thread's number and its team's size (0 and 1 outside a parallel region or without
// OpenMP): inside a parallel region, grain_block(n, t, team) is its block.
struct TeamMember {
  std::size_t t, team;
};
inline TeamMember team_member() {
#ifdef _OPENMP
  return {static_cast<std::size_t>(omp_get_thread_num()), static_cast<std::size_t>(omp_get_num_threads())};
#else
  return {0, 1};
#endif
}

}  // namespace ripples
