// Microbenchmarks (Google Benchmark) of the two kernels that dominate the DEM step: the contact
// loop and the neighbour-list build, plus the contact law alone and the spatial re-sort.
//   build/bench/bench_micro [--benchmark_filter=...]        (make bench-micro)
// Every grain set is a jittered lattice of the bed's packing (spacing 0.95 d, diameters
// 0.8-1.2 d, ~2.4 listed pairs per grain as in bed45k), 30 rows deep, in x-major order.
#include <benchmark/benchmark.h>

#ifdef _OPENMP
#include <omp.h>
#endif

#include <random>
#include <vector>

#include "ripples/dem/contacts.hpp"
#include "ripples/neighbor/neighbor_list.hpp"
#include "ripples/physics/contact_law.hpp"

using namespace ripples;

namespace {

constexpr std::size_t kRows = 30;

real box_length(std::size_t n) { return 0.95 * static_cast<real>((n + kRows - 1) / kRows); }

Grains lattice(std::size_t n, std::uint64_t seed = 5) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<real> dia(0.8, 1.2), jit(-0.05, 0.05), vel(-0.1, 0.1);
  Grains g;
  g.reserve(n);
  for (std::size_t k = 0; k < n; ++k)
    g.add(dia(rng), 0.5 + 0.95 * static_cast<real>(k / kRows) + jit(rng), 0.6 + 0.95 * static_cast<real>(k % kRows) + jit(rng),
          vel(rng), vel(rng), vel(rng));
  return g;
}

// A lattice of n grains in its box, with its neighbour list built (skin 0.2 d, as bed45k).
struct Packing {
  explicit Packing(std::size_t n) : lx(box_length(n)), g(lattice(n)) {
    nl.configure(lx, 0.2, 0.6);
    nl.build(g, history);
  }
  real lx;
  Grains g;
  NeighborList nl;
  std::vector<real> history;
};

void set_threads([[maybe_unused]] int t) {
#ifdef _OPENMP
  omp_set_num_threads(t);
#endif
}

// The contact law on its own: geometry, relative velocity and force of a pair, over 4,096
// precomputed pair states (in L1), so the loop measures the arithmetic.
void BM_ContactLaw(benchmark::State& state) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<real> u(-1, 1), o(0, 0.01);
  constexpr std::size_t m = 4096;
  std::vector<real> dx(m), dz(m), dvx(m), dvz(m), w(m), xi(m);
  for (std::size_t k = 0; k < m; ++k) {
    const real a = 3.14159 * u(rng), d = 1 - o(rng);
    dx[k] = d * std::cos(a), dz[k] = d * std::sin(a), dvx[k] = u(rng), dvz[k] = u(rng), w[k] = u(rng), xi[k] = 1e-4 * u(rng);
  }
  const ContactParams p;
  for (auto _ : state) {
    real sum = 0;
    for (std::size_t k = 0; k < m; ++k) {
      const real dist = std::sqrt(dx[k] * dx[k] + dz[k] * dz[k]);
      const PairGeometry geo = pair_geometry(dx[k], dz[k], dist, 0.5, 0.5);
      const RelativeVelocity rv = relative_velocity(geo.nx, geo.nz, dvx[k], dvz[k], 0.5, w[k], 0.5, -w[k]);
      const ContactForce f = contact_force(p, geo.overlap, rv.vn, rv.vt, xi[k], 1e-3);
      sum += f.fn + f.ft + f.xi;
    }
    benchmark::DoNotOptimize(sum);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * m));
}
BENCHMARK(BM_ContactLaw);

// compute_pair_contacts over the half list: range(0) grains, range(1) threads. Items: pairs.
void BM_PairContacts(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  Packing pk(n);
  ContactWorkspace ws;
  const ContactParams p;
  set_threads(static_cast<int>(state.range(1)));
  for (auto _ : state) {
    const ContactStats st = compute_pair_contacts(pk.g, pk.nl, pk.history, p, pk.lx, 1e-3, ws);
    benchmark::DoNotOptimize(st);
  }
  set_threads(1);
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * pk.nl.pair_count()));
  state.counters["pairs_per_grain"] = static_cast<double>(pk.nl.pair_count()) / static_cast<double>(n);
}
BENCHMARK(BM_PairContacts)->ArgsProduct({{2000, 45000, 450000}, {1, 2}})->UseRealTime()->Unit(benchmark::kMicrosecond);

// NeighborList::build from scratch (cell grid, half list, history merge). Items: grains.
void BM_NeighborBuild(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  Packing pk(n);
  for (auto _ : state) {
    pk.nl.build(pk.g, pk.history);
    benchmark::DoNotOptimize(pk.history.data());
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * n));
}
BENCHMARK(BM_NeighborBuild)->Arg(2000)->Arg(45000)->Arg(450000)->Unit(benchmark::kMicrosecond);

// The spatial re-sort: the order, the history renumbering and the permutation of every array
// (what Simulation does every neighbor.sort_every steps). Items: grains.
void BM_SpatialSort(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  Packing pk(n);
  std::vector<std::uint32_t> order, new_index(n);
  Grains::Scratch scratch;
  for (auto _ : state) {
    pk.nl.spatial_order(pk.g, order);
    for (std::size_t k = 0; k < n; ++k) new_index[order[k]] = static_cast<std::uint32_t>(k);
    pk.nl.renumber(new_index, pk.history);
    pk.g.reorder(order, scratch);
    pk.nl.build(pk.g, pk.history);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * n));
}
BENCHMARK(BM_SpatialSort)->Arg(45000)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
