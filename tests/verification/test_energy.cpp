// Property tests of the time step: energy conservation without dissipation, energy decay with it.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "ripples/engine/simulation.hpp"

using namespace ripples;

namespace {

// 300 grains of diameters in [0.8, 1.2] on a loose lattice in a 30 x 30 box, random velocities:
// they collide with each other, the floor and the top wall many times.
Simulation gas(real gamma_n, real mu, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<real> dia(0.8, 1.2), vel(-3, 3);
  Grains g;
  for (int k = 0; k < 300; ++k)
    g.add(dia(rng), 0.75 + 1.5 * (k % 20), 0.75 + 1.5 * (k / 20), vel(rng), vel(rng), 0);
  SimParams p;
  p.box.lx = 30;
  p.box.height = 30;
  p.gravity = 1;
  p.contact = {5000, gamma_n, 5000.0 * 2 / 7, gamma_n / 2, mu};
  p.dt = binary_contact_time(5000, 0, 0.8 * 0.8 * 0.8 / 2) / 30;
  return Simulation(std::move(g), p);
}

}  // namespace

TEST(Energy, ConservedWithoutDampingAndFriction) {
  Simulation sim = gas(0, 0, 7);
  const real e0 = sim.energy().total();
  real worst = 0;
  std::uint64_t collisions = 0;
  std::size_t prev_contacts = 0;
  for (int n = 0; n < 40000; ++n) {
    sim.step();
    const std::size_t c = sim.last_contacts().contacts;
    if (c > prev_contacts) collisions += c - prev_contacts;
    prev_contacts = c;
    if (n % 10 == 0) worst = std::max(worst, std::fabs(sim.energy().total() - e0) / e0);
  }
  // Many collisions: each of the 300 grains starts tens of contacts.
  EXPECT_GT(collisions, 10000u);
  std::printf("energy: %llu contacts started, worst relative error %.3g\n",
              static_cast<unsigned long long>(collisions), worst);
  // Velocity Verlet has no secular drift; its error is set by the steps at which a contact
  // switches on or off inside a step, O(dt) per event with random sign. Measured: a few 1e-4 of
  // the total over 40,000 steps; the tolerance 2e-3 leaves room for another seed, not for a
  // wrong force (a factor 2 in a spring force alone breaks it by far).
  EXPECT_LT(worst, 2e-3) << "collisions: " << collisions;
}

TEST(Energy, NeverRisesWithDampingAndFriction) {
  Simulation sim = gas(4.7, 0.5, 11);
  real prev = sim.energy().total();
  const real e0 = prev, k0 = sim.energy().kinetic;
  real largest_rise = 0;
  for (int n = 0; n < 40000; ++n) {
    sim.step();
    if (n % 10 == 0) {
      const real e = sim.energy().total();
      largest_rise = std::max(largest_rise, e - prev);
      prev = e;
    }
  }
  // The dissipative run settles: its kinetic energy falls from 912 to 5e-4 (seed 11) over the
  // 30 sqrt(d/g), far below the 1e-3 of the start asked (without the dashpots it stays O(1): the
  // conservative test above) ...
  std::printf("dissipative gas: kinetic energy %.4g of %.4g at the start\n", sim.energy().kinetic, k0);
  EXPECT_LT(prev, e0);
  EXPECT_LT(sim.energy().kinetic, 1e-3 * k0);
  // ... and never gains energy between two samples beyond the integrator's own error, which the
  // conservative test bounds at 2e-3 of the total over the whole run.
  EXPECT_LT(largest_rise, 1e-4 * e0);
}
