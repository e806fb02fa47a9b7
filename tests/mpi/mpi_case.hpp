// The small case of the MPI tests (tests/mpi): a rough floor and 480 grains of diameters
// 0.8-1.2 d dropped on it with a drift of 1.5 sqrt(g d) along x, under a wind of u_* = 5 sqrt(g d)
// that they slow down; and what the tests measure on it.
#pragma once

#include <cmath>
#include <cstdint>
#include <memory>
#include <vector>

#include "ripples/engine/simulation.hpp"

namespace ripples::mpi_test {

struct Case {
  Grains grains;
  SimParams params;
  WindSettings wind;
};

// The grains in the reverse order (their ids kept): the yardstick's serial run.
inline void reverse_order(Grains& g) {
  std::vector<std::uint32_t> order(g.size());
  for (std::size_t k = 0; k < g.size(); ++k) order[k] = static_cast<std::uint32_t>(g.size() - 1 - k);
  Grains::Scratch scratch;
  g.reorder(order, scratch);
}

// drifting_block: a quarter of the grains (from x = 24 d), drifting 3 sqrt(g d) faster along x (a block
// that moves across the slabs and the seam: the test of rebalancing).
inline Case make_case(bool reversed, bool drifting_block = false) {
  Case c;
  c.params.box.lx = 48;
  c.params.box.height = 40;
  c.params.dt = 5e-4;
  c.params.skin = 0.2;
  c.params.sort_every = 0;
  Grains g;
  for (int i = 0; i < 48; ++i) g.add(1, i + 0.5, 0.5, 0, 0, 0, true);  // the rough floor
  std::uint64_t state = 12345;
  auto uniform = [&] {  // a fixed LCG: the same case everywhere
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(state >> 11) * 0x1.0p-53;
  };
  for (int row = 0; row < 12; ++row)
    for (int k = 0; k < (drifting_block ? 10 : 40); ++k) {
      const double dia = 0.8 + 0.4 * uniform();
      g.add(dia, (k + (drifting_block ? 20.5 : 0.5)) * 1.2, 1.8 + 1.3 * row, (drifting_block ? 4.5 : 1.5) + 0.2 * (uniform() - 0.5),
            0.2 * (uniform() - 0.5));
    }
  for (std::size_t i = 0; i < g.size(); ++i) g.id[i] = i;
  if (reversed) reverse_order(g);
  c.grains = std::move(g);
  c.wind.control.u_star = 5;
  return c;
}

// Sorted by id: the grains of a serial run.
inline Grains by_id(const Grains& g) {
  std::vector<std::uint32_t> order(g.size());
  for (std::size_t k = 0; k < g.size(); ++k) order[g.id[k]] = static_cast<std::uint32_t>(k);
  Grains out = g;
  Grains::Scratch scratch;
  out.reorder(order, scratch);
  return out;
}

inline double largest_difference(const Grains& a, const Grains& b, real lx) {
  double d = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    d = std::max(d, std::fabs(static_cast<double>(min_image(a.x[i] - b.x[i], lx))));
    d = std::max(d, std::fabs(static_cast<double>(a.z[i] - b.z[i])));
    d = std::max(d, std::fabs(static_cast<double>(a.vx[i] - b.vx[i])));
    d = std::max(d, std::fabs(static_cast<double>(a.vz[i] - b.vz[i])));
    d = std::max(d, std::fabs(static_cast<double>(a.omega[i] - b.omega[i])));
  }
  return d;
}

// Every grain of a simulation, by id, on every rank (a collective with a domain).
inline Grains all_grains(const Simulation& sim) {
  return sim.domain() ? sim.domain()->gather(sim.grains()) : by_id(sim.grains());
}

// Bit for bit: positions, velocities, spins and loads.
inline bool identical(const Grains& a, const Grains& b) {
  return a.x == b.x && a.z == b.z && a.vx == b.vx && a.vz == b.vz && a.omega == b.omega && a.fx == b.fx &&
         a.fz == b.fz && a.torque == b.torque && a.id == b.id;
}

inline Simulation start(const Case& c, std::shared_ptr<Domain> domain) {
  Simulation sim(c.grains, c.params, {}, std::move(domain));
  sim.enable_wind(c.wind, 0.6, 16);
  return sim;
}

}  // namespace ripples::mpi_test
