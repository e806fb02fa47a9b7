// The fused first half step (dem/integrator: first_half_step) against the separate operations it
// replaces, called one after the other: kick, drift, the rebuild check, reset_forces and
// compute_floor_contacts. Same expressions in the same order, so the results must be equal bit
// for bit (EXPECT_EQ on doubles), on grains chosen to take every branch: crossing x = 0 and
// x = L_x, reflected at the top wall, on the floor and leaving it (wall springs), fixed, moved
// beyond and within the rebuild distance; with many more grains than one SIMD vector holds and
// a count that leaves a remainder, on 1 and 2 threads (from kParallelMinGrains grains).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "ripples/core/box.hpp"
#include "ripples/core/threads.hpp"
#include "ripples/dem/contacts.hpp"
#include "ripples/dem/integrator.hpp"

using namespace ripples;

namespace {

constexpr real kLx = 40, kHeight = 30, kGravity = 1, kDt = 1e-3;

struct Case {
  Grains g;
  std::vector<real> wall, x0, z0, limit2;  // limit2: (skin_i/2)^2, per grain
};

Case random_case(std::size_t n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<real> u(0, 1);
  Case c;
  for (std::size_t i = 0; i < n; ++i) {
    const real dia = 0.8 + 0.4 * u(rng);
    const real r = 0.5 * dia;
    real x = kLx * u(rng), z = r + 20 * u(rng);
    real vx = 4 * (u(rng) - 0.5), vz = 4 * (u(rng) - 0.5);
    switch (i % 7) {
      case 0: x = kLx - 1e-4 * u(rng), vx = 5; break;                       // crosses L_x
      case 1: x = 1e-4 * u(rng), vx = -5; break;                            // crosses 0
      case 2: z = kHeight - r - 1e-4 * u(rng), vz = 6; break;               // reflected at the top
      case 3: z = r - 1e-3 * u(rng); break;                                 // on the floor
      case 4: z = r + 1e-4 * u(rng), vz = 0.5; break;                       // leaving the floor
      default: break;
    }
    const bool fixed = i % 11 == 5;
    c.g.add(dia, x, z, vx, vz, 3 * (u(rng) - 0.5), fixed);
    if (fixed) c.g.z.back() = r - 1e-3;  // a glued grain below its radius: no floor contact
    c.g.fx.back() = 50 * (u(rng) - 0.5);
    c.g.fz.back() = 50 * (u(rng) - 0.5);
    c.g.torque.back() = 5 * (u(rng) - 0.5);
    c.wall.push_back(i % 3 == 0 ? 1e-4 * (u(rng) - 0.5) : 0);
    // A reference position: most grains within the rebuild distance, across the periodic seam too.
    c.x0.push_back(wrap(c.g.x.back() + 0.01 * (u(rng) - 0.5), kLx));
    c.z0.push_back(c.g.z.back() + 0.01 * (u(rng) - 0.5));
    c.limit2.push_back(i % 2 ? 0.01 : 0.25);  // skins of 0.2 and 1 d
  }
  return c;
}

FirstHalfParams params() { return {0.5 * kDt, kDt, kLx, kHeight, kGravity, ContactParams{}}; }

// The separate operations, in the order first_half_step documents.
FirstHalfResult reference(Case& c) {
  const FirstHalfParams p = params();
  kick(c.g, p.half_dt);
  drift(c.g, p.dt, p.lx, p.height);
  FirstHalfResult r;
  for (std::size_t i = 0; i < c.g.size(); ++i) {
    const real dx = min_image(c.g.x[i] - c.x0[i], kLx), dz = c.g.z[i] - c.z0[i];
    r.moved = r.moved || dx * dx + dz * dz > c.limit2[i];
  }
  reset_forces(c.g, p.gravity);
  r.floor = compute_floor_contacts(c.g, c.wall, p.contact, p.dt);
  return r;
}

void expect_same(const Case& a, const Case& b) {
  for (std::size_t i = 0; i < a.g.size(); ++i) {
    ASSERT_EQ(a.g.x[i], b.g.x[i]) << i;
    ASSERT_EQ(a.g.z[i], b.g.z[i]) << i;
    ASSERT_EQ(a.g.vx[i], b.g.vx[i]) << i;
    ASSERT_EQ(a.g.vz[i], b.g.vz[i]) << i;
    ASSERT_EQ(a.g.omega[i], b.g.omega[i]) << i;
    ASSERT_EQ(a.g.fx[i], b.g.fx[i]) << i;
    ASSERT_EQ(a.g.fz[i], b.g.fz[i]) << i;
    ASSERT_EQ(a.g.torque[i], b.g.torque[i]) << i;
    ASSERT_EQ(a.wall[i], b.wall[i]) << i;
  }
}

void check(std::size_t n, std::uint64_t seed) {
  Case fused = random_case(n, seed);
  Case separate = fused;
  const FirstHalfResult want = reference(separate);
  const FirstHalfResult got = first_half_step(fused.g, params(), fused.wall, fused.x0, fused.z0, fused.limit2);
  expect_same(fused, separate);
  EXPECT_EQ(got.moved, want.moved);
  EXPECT_EQ(got.floor.contacts, want.floor.contacts);
  EXPECT_EQ(got.floor.max_overlap, want.floor.max_overlap);
  EXPECT_GT(want.floor.contacts, 0u);  // the case does exercise the floor
}

}  // namespace

TEST(FirstHalfStep, EqualsTheSeparateOperationsBitForBit) {
  check(1003, 1);
  check(17, 2);
}

TEST(FirstHalfStep, EqualsTheSeparateOperationsOnThreads) {
#ifdef _OPENMP
  const int threads = omp_get_max_threads();
  omp_set_num_threads(2);
#endif
  check(static_cast<std::size_t>(kParallelMinGrains) + 333, 3);
#ifdef _OPENMP
  omp_set_num_threads(threads);
#endif
}

TEST(FirstHalfStep, SeesAGrainThatMovedBeyondTheRebuildDistance) {
  Case c = random_case(500, 4);
  for (std::size_t i = 0; i < c.g.size(); ++i) c.x0[i] = c.g.x[i], c.z0[i] = c.g.z[i];
  c.g.vx.assign(c.g.size(), 0);
  c.g.vz.assign(c.g.size(), 0);
  c.g.fx.assign(c.g.size(), 0);
  c.g.fz.assign(c.g.size(), 0);
  Case far = c;
  EXPECT_FALSE(first_half_step(c.g, params(), c.wall, c.x0, c.z0, c.limit2).moved);
  // Grain 250 (skin 1 d, limit 0.5 d) at 0.4 d from its reference across the periodic seam (x0 near
  // L_x, x near 0): within its own limit; grain 251 (skin 0.2 d) at 0.1 + 1e-9 d: beyond its own.
  Case near = far;
  near.x0[250] = kLx - 0.2;
  near.g.x[250] = 0.2;
  near.g.z[250] = near.z0[250];
  EXPECT_FALSE(first_half_step(near.g, params(), near.wall, near.x0, near.z0, near.limit2).moved);
  far.x0[251] = kLx - 0.05;
  far.g.x[251] = 0.05 + 1e-9;
  far.g.z[251] = far.z0[251];
  EXPECT_TRUE(first_half_step(far.g, params(), far.wall, far.x0, far.z0, far.limit2).moved);
  // Never built (no reference): moved.
  EXPECT_TRUE(first_half_step(c.g, params(), c.wall, {}, {}, {}).moved);
}
