// Transport diagnostics (analysis/transport_diagnostics) on grains moved along prescribed
// trajectories, against closed forms: a ballistic hop z(t) = v0 t - t^2/2 (g = 1) crosses a level
// h at t = v0 -+ sqrt(v0^2 - 2h), so its hop length there is l = 2 u sqrt(v0^2 - 2h) and its hop
// height v0^2/2 - h; the upward flux density integrates to V * rise / (phi_b A T).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "ripples/analysis/transport_diagnostics.hpp"

using namespace ripples;

namespace {

constexpr real kPi = std::numbers::pi_v<real>;

TransportDiagnosticsParams params() {
  TransportDiagnosticsParams p;
  p.lx = 50;
  p.phi_b = 0.6;
  p.dz = 0.25;
  p.z_max = 60;
  p.level_min = 1;  // levels at 1, 2, ..., 10
  p.level_step = 1;
  p.levels = 10;
  p.reptation_height = 3;
  return p;
}

// One grain of diameter 1 on a ballistic hop from (x0, 0): velocity (u, v0), gravity 1.
struct Hop {
  real x0, u, v0;
  real z(real t) const { return v0 * t - t * t / 2; }
  real duration() const { return 2 * v0; }
};

// Runs the hop, sampled every dt, then `rest` more time at rest on z = 0; returns the block.
DiagnosticsBlock run_hop(const TransportDiagnosticsParams& p, const Hop& hop, real dt, real rest,
                         real* q_max = nullptr) {
  Grains g;
  g.add(1, hop.x0, 0);
  TransportDiagnostics diag(p, g);
  const auto steps = static_cast<long>(std::llround((hop.duration() + rest) / dt));
  for (long s = 1; s <= steps; ++s) {
    const real t = static_cast<real>(s) * dt;
    const bool flying = t <= hop.duration() + 1e-12;
    g.x[0] = std::fmod(hop.x0 + hop.u * std::min(t, hop.duration()), p.lx);
    g.z[0] = flying ? hop.z(t) : 0;
    g.vx[0] = flying ? hop.u : 0;
    g.vz[0] = flying ? hop.v0 - t : 0;
    const real q = diag.sample(g, dt);
    if (q_max) *q_max = std::max(*q_max, q);
  }
  return diag.take_block();
}

real sum(const std::vector<real>& v, std::size_t from, std::size_t count) {
  real s = 0;
  for (std::size_t k = from; k < from + count; ++k) s += v[k];
  return s;
}

}  // namespace

TEST(TransportDiagnostics, BallisticHopGivesItsLengthAndHeightAtEveryLevel) {
  const TransportDiagnosticsParams p = params();
  const Hop hop{10, 4, 4.1};  // apex 8.405 d (between two levels), hop length 32.8 d at z = 0
  const real dt = 1e-3;
  const DiagnosticsBlock b = run_hop(p, hop, dt, 2);
  TransportDiagnostics probe(p, Grains{});
  const std::vector<real>& le = probe.length_edges();
  const std::vector<real>& he = probe.height_edges();
  const real V = kPi / 6, T = b.duration, rate = V / (p.phi_b * p.lx * T);
  for (std::size_t k = 0; k < p.levels; ++k) {
    const real h = p.level(k);
    const real disc = hop.v0 * hop.v0 - 2 * h;
    if (disc <= 0) {  // the grain never reaches this level
      EXPECT_EQ(b.hops[k], 0) << "level " << h;
      continue;
    }
    EXPECT_EQ(b.hops[k], 1) << "level " << h;
    const real l = 2 * hop.u * std::sqrt(disc), height = hop.v0 * hop.v0 / 2 - h;
    // One landing of volume V in the bin holding l: psi * bin width = V / (phi_b A T).
    std::size_t bin = 0;
    while (le[bin + 1] <= l) ++bin;
    EXPECT_NEAR(b.psi[k * p.length_bins + bin] * (le[bin + 1] - le[bin]), rate, 1e-12 * rate) << "level " << h;
    EXPECT_NEAR(b.deposition[k * 2] + b.deposition[k * 2 + 1], rate, 1e-12 * rate);
    real integral = 0;
    for (std::size_t j = 0; j < p.length_bins; ++j) integral += b.psi[k * p.length_bins + j] * (le[j + 1] - le[j]);
    EXPECT_NEAR(integral, rate, 1e-12 * rate);
    // ... and equals the upward flux density phi in the slab just above the level (one crossing:
    // V v_z (dz / v_z) / (phi_b A dz T)); the samples are 4e-3 d apart in a 0.25 d slab: 5 %.
    EXPECT_NEAR(b.phi[static_cast<std::size_t>(std::llround(h / p.dz))], rate, 0.05 * rate) << "level " << h;
    // Hop flux V l / (phi_b A T): l is found to the sample spacing u dt at each end.
    const real pop_flux = b.hop_flux[k * 2 + kReptation] + b.hop_flux[k * 2 + kSaltation];
    EXPECT_NEAR(pop_flux / rate, l, 2 * hop.u * dt + 1e-9) << "level " << h;
    // Population by hop height (3 d): the apex is found to within the sample spacing v dt.
    const std::size_t pop = height < p.reptation_height ? kReptation : kSaltation;
    EXPECT_NEAR(b.deposition[k * 2 + pop], rate, 1e-12 * rate) << "level " << h;
    EXPECT_EQ(b.deposition[k * 2 + (1 - pop)], 0) << "level " << h;
    std::size_t hb = 0;
    while (he[hb + 1] <= height) ++hb;
    EXPECT_NEAR(b.hop_height[k * p.height_bins + hb] * (he[hb + 1] - he[hb]), rate, 1e-12 * rate);
  }
}

TEST(TransportDiagnostics, HopAcrossThePeriodicSeamKeepsItsLength) {
  const TransportDiagnosticsParams p = params();
  const Hop hop{45, 4, 4};  // starts 5 d before the seam, lands 27 d after it
  const DiagnosticsBlock b = run_hop(p, hop, 1e-3, 1);
  const real V = kPi / 6, rate = V / (p.phi_b * p.lx * b.duration);
  const real l = 2 * hop.u * std::sqrt(hop.v0 * hop.v0 - 2 * p.level(0));
  EXPECT_NEAR((b.hop_flux[0] + b.hop_flux[1]) / rate, l, 1e-2);
}

TEST(TransportDiagnostics, FluxDensitiesIntegrateToClosedForms) {
  const TransportDiagnosticsParams p = params();
  const Hop hop{0, 3, 4};
  const real dt = 1e-3;
  const DiagnosticsBlock b = run_hop(p, hop, dt, 0);
  const real V = kPi / 6, T = b.duration;
  // Upward flux density: sum over bins of phi dz = (1/(phi_b A T)) int V max(v_z, 0) dt
  //   = V * (apex - 0) / (phi_b A T), to the rectangle rule's O(dt) error.
  real up = 0;
  for (real v : b.phi) up += v * p.dz;
  const real expect_up = V * (hop.v0 * hop.v0 / 2) / (p.phi_b * p.lx * T);
  EXPECT_NEAR(up, expect_up, 1e-3 * expect_up);
  // Horizontal flux density integrates to q_s = V u / (phi_b A) while it flies the whole block.
  real q = 0;
  for (real v : b.flux) q += v * p.dz;
  EXPECT_NEAR(q, V * hop.u / (p.phi_b * p.lx), 1e-9);
  EXPECT_NEAR(b.q_s, V * hop.u / (p.phi_b * p.lx), 1e-9);
}

TEST(TransportDiagnostics, HopsUnderwayAtTheStartAreNotCounted) {
  // A grain already above the levels when the diagnostics start has no take-off: its landing
  // must not be counted as a hop of made-up length.
  TransportDiagnosticsParams p = params();
  Grains g;
  g.add(1, 0, 5.5);
  TransportDiagnostics diag(p, g);
  for (int s = 1; s <= 100; ++s) {
    g.z[0] = 5.5 - 0.06 * s;  // falls to -0.5 d
    g.vz[0] = -6;
    diag.sample(g, 0.01);
  }
  const DiagnosticsBlock b = diag.take_block();
  for (std::size_t k = 0; k < p.levels; ++k) EXPECT_EQ(b.hops[k], 0);
}

TEST(TransportDiagnostics, CollisionsAreBinnedPerAreaTimeAndHeight) {
  const TransportDiagnosticsParams p = params();
  Grains g;
  g.add(1, 0, 0);
  TransportDiagnostics diag(p, g);
  diag.sample(g, 2);
  const std::vector<real> heights = {0.1, 0.2, 3.6, -1, 1e6};  // the last two outside the profile
  diag.add_collisions(heights);
  const DiagnosticsBlock b = diag.take_block();
  const real unit = 1 / (p.lx * p.dz * 2);
  EXPECT_DOUBLE_EQ(b.collisions[0], 2 * unit);
  EXPECT_DOUBLE_EQ(b.collisions[14], unit);  // 3.6 / 0.25 = 14.4
  real total = 0;
  for (real c : b.collisions) total += c;
  EXPECT_DOUBLE_EQ(total, 3 * unit);
}

TEST(TransportDiagnostics, BlocksStartAfresh) {
  const TransportDiagnosticsParams p = params();
  Grains g;
  g.add(1, 0, 0.5, 2, 0);
  TransportDiagnostics diag(p, g);
  diag.sample(g, 1);
  const DiagnosticsBlock first = diag.take_block();
  g.vx[0] = 1;
  diag.sample(g, 1);
  const DiagnosticsBlock second = diag.take_block();
  EXPECT_NEAR(first.q_s / second.q_s, 2, 1e-12);
  EXPECT_EQ(second.samples, 1u);
}
