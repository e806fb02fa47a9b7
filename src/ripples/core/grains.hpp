// Grain state as a structure of arrays (one array per property).
//
// Units: length d (mean diameter), time sqrt(d/g), mass m (mass of a grain of diameter d).
// Grains move in the x-z plane and spin about y; omega is the y component of the angular velocity,
// so the velocity of a material point at offset (rx, rz) from the centre is
// (vx + omega*rz, vz - omega*rx), and a force (Fx, Fz) applied there gives torque rz*Fx - rx*Fz.
#pragma once

#include <cstdint>
#include <cstddef>
#include <span>
#include <vector>

#include "ripples/core/real.hpp"

namespace ripples {

struct Grains {
  // Kinematics.
  std::vector<real> x, z;    // centre position; x in [0, Lx)
  std::vector<real> vx, vz;  // centre velocity
  std::vector<real> omega;   // spin about y
  // Accumulated loads of the current step.
  std::vector<real> fx, fz, torque;
  // Properties.
  std::vector<real> radius;
  std::vector<real> inv_mass;     // 0 for fixed grains
  std::vector<real> inv_inertia;  // 0 for fixed grains
  std::vector<std::uint8_t> fixed;  // 1: glued (floor or user-fixed), never moves
  std::vector<std::uint64_t> id;    // stable identity, survives re-ordering

  // Domain decomposition (several ranks): the last `ghosts` grains are copies of grains that
  // other ranks own, kept for the contacts of this rank's grains; they are neither integrated
  // nor given fluid forces here. 0 on one rank.
  std::size_t ghosts = 0;

  std::size_t size() const { return x.size(); }
  std::size_t owned() const { return x.size() - ghosts; }  // the grains this rank integrates

  // Appends a grain of diameter dia (in d) with the density of the reference grain:
  // mass = dia^3 m, moment of inertia = mass dia^2 / 10 (solid sphere).
  void add(real dia, real x0, real z0, real vx0 = 0, real vz0 = 0, real omega0 = 0,
           bool is_fixed = false);

  void reserve(std::size_t n);
  void clear();
  real mass(std::size_t i) const;  // from the diameter, also for fixed grains
  // Grain i's inverse mass and inertia from its diameter, as add() sets them for a free grain
  // (the quiescent bed zeroes them while it holds a grain).
  void set_free_masses(std::size_t i);
  real diameter(std::size_t i) const { return 2 * radius[i]; }
  std::size_t count_free() const;

  // Re-orders every array: grain k of the result is grain order[k] of before (order is a
  // permutation of 0..size()-1). The scratch buffers are swapped with the arrays, so a caller that
  // keeps them re-orders without allocating after the first time.
  struct Scratch {
    std::vector<real> r;
    std::vector<std::uint8_t> u8;
    std::vector<std::uint64_t> u64;
  };
  void reorder(std::span<const std::uint32_t> order, Scratch& scratch);
};

// out[k] = v[order[k]] for every k, then v and out swapped (out keeps v's old buffer).
template <class T>
void permute(std::vector<T>& v, std::span<const std::uint32_t> order, std::vector<T>& out) {
  out.resize(order.size());
  for (std::size_t k = 0; k < order.size(); ++k) out[k] = v[order[k]];
  v.swap(out);
}

}  // namespace ripples
