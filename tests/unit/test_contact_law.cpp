// Unit tests of the contact law (physics/contact_law.hpp) against values worked by hand.
#include <gtest/gtest.h>

#include <cmath>

#include "ripples/physics/contact_law.hpp"

using namespace ripples;

namespace {
const ContactParams kDac12{};  // kn 5000, gamma_n 4.7, kt 5000*2/7, gamma_t 2.35, mu 0.5
}

TEST(ContactLaw, NormalForceIsSpringPlusDashpot) {
  // overlap 1e-3 d, approaching at 0.2 sqrt(gd): 5000*1e-3 + 4.7*0.2 = 5.94 m g.
  const ContactForce f = contact_force(kDac12, 1e-3, -0.2, 0, 0, 1e-3);
  EXPECT_NEAR(f.fn, 5.94, 1e-12);
  EXPECT_EQ(f.ft, 0);
  EXPECT_EQ(f.xi, 0);
}

TEST(ContactLaw, NormalForceIsClampedAtZero) {
  // Separating fast: 5000*1e-4 - 4.7*1.0 = -4.2 < 0: no attraction.
  const ContactForce f = contact_force(kDac12, 1e-4, 1.0, 0.3, 0, 1e-3);
  EXPECT_EQ(f.fn, 0);
  // With no normal force, friction allows no tangential force either.
  EXPECT_EQ(f.ft, 0);
  // ... and the spring is left at the value that gives zero force: -kt xi - gamma_t vt = 0.
  EXPECT_NEAR(-kDac12.kt * f.xi - kDac12.gamma_t * 0.3, 0, 1e-12);
}

TEST(ContactLaw, TangentialSpringBelowCoulombLimit) {
  // Stuck contact: xi = 1e-4 + 0.01*1e-3 = 1.1e-4; Ft = -(10000/7)*1.1e-4 - 2.35*0.01
  // = -0.157142857... - 0.0235 = -0.180642857...; fn = 5 m g, mu fn = 2.5: not sliding.
  const ContactForce f = contact_force(kDac12, 1e-3, 0, 0.01, 1e-4, 1e-3);
  EXPECT_NEAR(f.fn, 5.0, 1e-12);
  EXPECT_NEAR(f.ft, -(10000.0 / 7) * 1.1e-4 - 2.35 * 0.01, 1e-12);
  EXPECT_NEAR(f.xi, 1.1e-4, 1e-15);
}

TEST(ContactLaw, TangentialForceSaturatesAtCoulomb) {
  // Large elongation: trial force far above mu fn = 0.5 * 5 = 2.5, opposite to xi.
  const ContactForce f = contact_force(kDac12, 1e-3, 0, 1.0, 0.01, 1e-3);
  EXPECT_NEAR(f.ft, -2.5, 1e-12);
  // The spring slips back so that the trial force equals the Coulomb force.
  EXPECT_NEAR(-kDac12.kt * f.xi - kDac12.gamma_t * 1.0, -2.5, 1e-12);
}

TEST(ContactLaw, NewtonsThirdLawAndTorques) {
  // Grain i at (0.3, 0.85), j at (0, 0): swap the roles and the force must reverse exactly.
  const real ri = 0.5, rj = 0.45, dt = 1e-3;
  const real xi = 0.3, zi = 0.85, xj = 0, zj = 0;
  const real vxi = 0.2, vzi = -0.5, wi = 1.5, vxj = -0.1, vzj = 0.3, wj = -0.7;
  auto force_on = [&](real xa, real za, real vxa, real vza, real wa, real ra, real xb, real zb,
                      real vxb, real vzb, real wb, real rb) {
    const real dx = xa - xb, dz = za - zb, dist = std::sqrt(dx * dx + dz * dz);
    const PairGeometry g = pair_geometry(dx, dz, dist, ra, rb);
    const RelativeVelocity v = relative_velocity(g.nx, g.nz, vxa - vxb, vza - vzb, ra, wa, rb, wb);
    const ContactForce f = contact_force(kDac12, g.overlap, v.vn, v.vt, 0, dt);
    struct {
      real fx, fz, torque, overlap, vt;
    } out{f.fn * g.nx - f.ft * g.nz, f.fn * g.nz + f.ft * g.nx, ra * f.ft, g.overlap, v.vt};
    return out;
  };
  const auto a = force_on(xi, zi, vxi, vzi, wi, ri, xj, zj, vxj, vzj, wj, rj);
  const auto b = force_on(xj, zj, vxj, vzj, wj, rj, xi, zi, vxi, vzi, wi, ri);
  ASSERT_GT(a.overlap, 0);
  EXPECT_NEAR(a.fx, -b.fx, 1e-12);
  EXPECT_NEAR(a.fz, -b.fz, 1e-12);
  // The tangential slip speed of the contact is the same seen from either grain.
  EXPECT_NEAR(a.vt, b.vt, 1e-12);
  // Torques: tau = r x F about each centre, computed directly from the contact point.
  const real dist = std::sqrt(xi * xi + zi * zi), nx = xi / dist, nz = zi / dist;
  const real rcx = -ri * nx, rcz = -ri * nz;  // contact point relative to i
  EXPECT_NEAR(a.torque, rcz * a.fx - rcx * a.fz, 1e-12);
  const real rcxj = rj * nx, rczj = rj * nz;  // contact point relative to j
  EXPECT_NEAR(b.torque, rczj * b.fx - rcxj * b.fz, 1e-12);
}

TEST(ContactLaw, SpinEntersTheSlipVelocity) {
  // Contact below a grain spinning at omega = 2 on a still wall, n = (0, 1): the bottom point
  // moves at vx - omega r = -1 along x, i.e. +1 along t = (-1, 0).
  const RelativeVelocity v = relative_velocity(0, 1, 0, 0, 0.5, 2.0, 0, 0);
  EXPECT_NEAR(v.vt, 1.0, 1e-15);
  EXPECT_NEAR(v.vn, 0.0, 1e-15);
}

TEST(ContactLaw, BinaryContactTimeOfDac12Pair) {
  // Two grains of mass m: m_eff = 1/2, omega0 = 100, beta = 4.7, t_c = pi/sqrt(1e4 - 22.09).
  EXPECT_NEAR(binary_contact_time(5000, 4.7, 0.5), M_PI / std::sqrt(1e4 - 4.7 * 4.7), 1e-14);
}
