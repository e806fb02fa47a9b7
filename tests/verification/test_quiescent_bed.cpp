// The quiescent bed (engine/quiescent_bed): held grains never move; a bed at rest stays held until
// an impact, and then only the grains near the impact wake; a checkpoint with held grains and
// kept springs restores bit for bit; the threaded step holds and wakes the grains the serial one
// does. Off, the step is unchanged (the fixed-seed runs of tests/cli compare run.h5 bit for bit).
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <numeric>
#include <random>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "ripples/engine/simulation.hpp"
#include "ripples/io/checkpoint.hpp"
#include "ripples/setup/bed.hpp"
#include "ripples/setup/params.hpp"
#include "ripples/run/run.hpp"

using namespace ripples;

namespace {

// A bed of 500 grains over L_x = 30 d (about 15 d deep), poured and settled once.
Config bed_case() {
  Config cfg;
  cfg.domain.lx = 30;
  cfg.domain.height = 200;
  cfg.bed.count = 500;
  cfg.bed.seed = 2;
  // Quick to hold (the defaults wait 2 sqrt(d/g) at checks 0.5 apart), and 3 d of bed above.
  cfg.quiescent.enabled = true;
  cfg.quiescent.hold_depth = 3;
  cfg.quiescent.wake_depth = 2;
  cfg.quiescent.check_interval = 0.1;
  cfg.quiescent.rest_time = 0.3;
  cfg.quiescent.wake_load = 5;
  return cfg;
}

const Bed& settled_bed() {
  static const Bed bed = initial_bed(bed_case(), nullptr, nullptr);
  return bed;
}

std::vector<std::uint8_t> held_set(const Simulation& sim) {
  std::vector<std::uint8_t> h(sim.grains().size());
  for (std::size_t i = 0; i < h.size(); ++i) h[i] = sim.quiescent()->held(i);
  return h;
}

// The settled bed under a wind of u_* = 6 (transport at the surface), its 10 highest grains
// launched downwind as if splashed.
std::unique_ptr<Simulation> blown_bed(const Config& cfg) {
  const Bed& bed = settled_bed();
  Grains g = bed.grains;
  std::vector<std::size_t> order(g.size());
  std::iota(order.begin(), order.end(), 0);
  std::partial_sort(order.begin(), order.begin() + 10, order.end(),
                    [&](std::size_t a, std::size_t b) { return g.z[a] > g.z[b]; });
  for (int k = 0; k < 10; ++k) g.vx[order[k]] = g.vz[order[k]] = 5;
  auto sim = std::make_unique<Simulation>(std::move(g), make_sim_params(cfg, bed.grains), bed.springs);
  const BedMeasure m = initial_bed_measure(cfg, bed.grains);
  WindConfig w = cfg.wind;
  w.u_star = 6;
  sim->enable_wind(wind_settings(w), m.phi_b, m.surface);
  return sim;
}

template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

TEST(QuiescentBed, HeldGrainsNeverMove) {
  auto sim = blown_bed(bed_case());
  const Grains& g = sim->grains();
  std::size_t held_steps = 0;  // grain-steps held at both ends of a step
  for (int k = 0; k < 3000; ++k) {
    const std::vector<std::uint8_t> before = held_set(*sim);
    const std::vector<real> x = g.x, z = g.z;
    const std::uint64_t sorts = sim->sort_count();
    sim->step();
    if (sim->sort_count() != sorts) continue;  // re-sorted: the indices changed
    for (std::size_t i = 0; i < g.size(); ++i) {
      if (!before[i] || !sim->quiescent()->held(i)) continue;
      ++held_steps;
      ASSERT_EQ(std::memcmp(&g.x[i], &x[i], sizeof(real)), 0) << "held grain " << i << " moved at step " << k;
      ASSERT_EQ(std::memcmp(&g.z[i], &z[i], sizeof(real)), 0) << "held grain " << i << " moved at step " << k;
      ASSERT_EQ(g.vx[i], 0);
      ASSERT_EQ(g.vz[i], 0);
      ASSERT_EQ(g.omega[i], 0);
    }
  }
  const QuiescentBed& q = *sim->quiescent();
  // Most of a bed 15 d deep lies 3 d under its surface; the wind moves only its top.
  EXPECT_GT(q.held_count(), g.count_free() / 3);
  EXPECT_GT(held_steps, 100000u);
  // The contact history (what a saved bed keeps) has the springs of the pairs of two held grains.
  std::vector<std::uint64_t> held_ids;
  for (std::size_t i = 0; i < g.size(); ++i)
    if (q.held(i)) held_ids.push_back(g.id[i]);
  std::sort(held_ids.begin(), held_ids.end());
  const ContactSprings springs = sim->springs();
  std::size_t both_held = 0;
  for (std::size_t k = 0; k < springs.spring.size(); ++k)
    both_held += std::binary_search(held_ids.begin(), held_ids.end(), springs.id_a[k]) &&
                 std::binary_search(held_ids.begin(), held_ids.end(), springs.id_b[k]);
  EXPECT_GT(both_held, q.held_count() / 2);
  // Held grains are at least wake_depth under the bed at the last check (else they were marked).
  for (std::size_t i = 0; i < g.size(); ++i)
    if (q.held(i)) EXPECT_GE(q.depth()[i], bed_case().quiescent.wake_depth) << i;
}

// A grain dropped from 20 d above the bed at rest: until it lands nothing wakes; then the grains
// under the impact wake, and the bed far from it stays held.
TEST(QuiescentBed, AnImpactWakesTheGrainsUnderIt) {
  const Config cfg = bed_case();
  const Bed& bed = settled_bed();
  Grains g = bed.grains;
  const real x0 = 15;
  real top = 0;
  for (std::size_t i = 0; i < g.size(); ++i)
    if (std::fabs(g.x[i] - x0) < 1) top = std::max(top, g.z[i] + g.radius[i]);
  g.add(1, x0, top + 20, 0, -4);  // lands at about 7 sqrt(g d), after 1.5 sqrt(d/g)
  const std::size_t drop = g.size() - 1;
  Simulation sim(std::move(g), make_sim_params(cfg, bed.grains), bed.springs);
  const Grains& s = sim.grains();
  auto index_of_drop = [&] {
    for (std::size_t i = 0; i < s.size(); ++i)
      if (s.id[i] == drop) return i;
    return s.size();
  };
  // Falling: the bed is held, nothing wakes.
  while (s.z[index_of_drop()] > top + 2) sim.step();
  const QuiescentBed& q = *sim.quiescent();
  ASSERT_GT(q.held_count(), s.count_free() / 3);
  EXPECT_EQ(q.wakes(), 0u);
  std::vector<std::uint64_t> held_ids;
  for (std::size_t i = 0; i < s.size(); ++i)
    if (q.held(i)) held_ids.push_back(s.id[i]);
  std::sort(held_ids.begin(), held_ids.end());
  // Landed: the grains held before that wake at some step (they may be held again later).
  std::vector<std::uint64_t> woken_ids;
  for (int k = 0; k < 1500; ++k) {
    sim.step();
    for (std::size_t i = 0; i < s.size(); ++i)
      if (!q.held(i) && std::binary_search(held_ids.begin(), held_ids.end(), s.id[i])) woken_ids.push_back(s.id[i]);
  }
  EXPECT_GT(q.wakes(), 0u);
  std::sort(woken_ids.begin(), woken_ids.end());
  woken_ids.erase(std::unique(woken_ids.begin(), woken_ids.end()), woken_ids.end());
  EXPECT_GT(woken_ids.size(), 0u);
  std::size_t far_held = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (!std::binary_search(held_ids.begin(), held_ids.end(), s.id[i])) continue;
    const real dx = std::fabs(min_image(s.x[i] - x0, cfg.domain.lx));
    if (std::binary_search(woken_ids.begin(), woken_ids.end(), s.id[i]))
      EXPECT_LT(dx, 8) << "grain " << s.id[i] << " woke " << dx << " d from the impact";
    else
      far_held += dx > 8;
  }
  EXPECT_GT(far_held, 100u);  // the bed far from the impact stayed held throughout
}

TEST(QuiescentBed, RestartIsBitForBit) {
  const Config cfg = bed_case();
  auto a = blown_bed(cfg);
  for (int k = 0; k < 1500; ++k) a->step();
  ASSERT_GT(a->quiescent()->held_count(), 0u);
  const std::string dir = (std::filesystem::path(::testing::TempDir()) /
                           ("ripples_test_quiescent_" + std::to_string(::getpid())))
                              .string();
  std::filesystem::create_directories(dir);
  const std::string path = dir + "/checkpoint.h5";
  {
    CheckpointWriter w(path);
    StateOut root = w.root();
    StateOut s = root.group("simulation");
    a->save_state(s);
    w.commit();
  }
  const CheckpointReader r(path);
  const WindSettings wind = [&] {
    WindConfig w = cfg.wind;
    w.u_star = 6;
    return wind_settings(w);
  }();
  Simulation b(r.root().group("simulation"), a->params(), &wind);
  const std::uint64_t events = a->quiescent()->holds() + a->quiescent()->wakes();
  for (int k = 0; k < 1500; ++k) {
    a->step();
    b.step();
  }
  std::filesystem::remove_all(dir);
  EXPECT_GT(a->quiescent()->holds() + a->quiescent()->wakes(), events);  // held and woken after the save
  const Grains &ga = a->grains(), &gb = b.grains();
  EXPECT_TRUE(same_bits(ga.x, gb.x));
  EXPECT_TRUE(same_bits(ga.z, gb.z));
  EXPECT_TRUE(same_bits(ga.vx, gb.vx));
  EXPECT_TRUE(same_bits(ga.vz, gb.vz));
  EXPECT_TRUE(same_bits(ga.omega, gb.omega));
  EXPECT_TRUE(same_bits(ga.fx, gb.fx));
  EXPECT_TRUE(same_bits(ga.fz, gb.fz));
  EXPECT_TRUE(same_bits(ga.inv_mass, gb.inv_mass));
  EXPECT_TRUE(same_bits(held_set(*a), held_set(b)));
  const ContactSprings sa = a->springs(), sb = b.springs();
  EXPECT_TRUE(same_bits(sa.spring, sb.spring));
  EXPECT_TRUE(same_bits(sa.id_a, sb.id_a));
  EXPECT_EQ(a->quiescent()->wakes(), b.quiescent()->wakes());
  EXPECT_EQ(a->quiescent()->holds(), b.quiescent()->holds());
}

// 12,000 grains (the step is threaded from 10,000) in a loose lattice that collapses: every grain
// 3 d under the top counts as at rest (rest_distance 1 d), so grains are held (in mid-air) and
// then woken as the lattice, falling at 1 sqrt(g d), lands on them. Threads sum the loads in another order, so positions agree to
// round-off, and the held set is the same.
TEST(QuiescentBed, ThreadedHoldsAndWakesTheSerialGrains) {
  auto run = [](int threads) {
    std::mt19937 rng(5);
    std::uniform_real_distribution<real> dia(0.8, 1.2), v(-0.3, 0.3);
    Grains g;
    const int per_row = 400, rows = 30;
    for (int j = 0; j < rows; ++j)
      for (int i = 0; i < per_row; ++i) g.add(dia(rng), 1.25 * (i + 0.5), 0.7 + 1.25 * j, v(rng), v(rng) - 1, v(rng));
    Config cfg;
    cfg.domain.lx = 1.25 * per_row;
    cfg.domain.height = 100;
    cfg.domain.floor = FloorKind::flat;
    cfg.quiescent.enabled = true;
    cfg.quiescent.hold_depth = 3;
    cfg.quiescent.wake_depth = 1;
    cfg.quiescent.rest_distance = 1;
    cfg.quiescent.rest_time = 0;
    cfg.quiescent.check_interval = 0.03;
    SimParams p = make_sim_params(cfg, g);
    p.skin = 0.2;
#ifdef _OPENMP
    omp_set_num_threads(threads);
#else
    (void)threads;
#endif
    auto sim = std::make_unique<Simulation>(std::move(g), p);
    for (int k = 0; k < 400; ++k) sim->step();
    return sim;
  };
  const auto serial = run(1);
  const auto threaded = run(2);
#ifdef _OPENMP
  omp_set_num_threads(1);
#endif
  const QuiescentBed &qs = *serial->quiescent(), &qt = *threaded->quiescent();
  ASSERT_GT(qs.holds(), 1000u);
  ASSERT_GT(qs.wakes(), 0u);
  EXPECT_EQ(qs.holds(), qt.holds());
  EXPECT_EQ(qs.wakes(), qt.wakes());
  EXPECT_TRUE(same_bits(held_set(*serial), held_set(*threaded)));
  const Grains &a = serial->grains(), &b = threaded->grains();
  ASSERT_TRUE(same_bits(a.id, b.id));
  real worst = 0;
  for (std::size_t i = 0; i < a.size(); ++i)
    worst = std::max({worst, std::fabs(a.x[i] - b.x[i]), std::fabs(a.z[i] - b.z[i])});
  EXPECT_LT(worst, 1e-9);  // round-off of a few hundred steps (positions of order 1-500 d)
}

}  // namespace

namespace {

// The bed of a case with the option is poured and settled by the full model (the option is the
// run's), so it is the bed of the same case without it, bit for bit; and grains that leave a
// simulation while held (zero inverse mass) move again in the next one.
TEST(QuiescentBed, ThePouredBedIsTheFullModelsAndHeldGrainsMoveAgainElsewhere) {
  Config off = bed_case();
  off.quiescent.enabled = false;
  const Bed a = initial_bed(bed_case(), nullptr, nullptr), b = initial_bed(off, nullptr, nullptr);
  EXPECT_TRUE(same_bits(a.grains.x, b.grains.x));
  EXPECT_TRUE(same_bits(a.grains.z, b.grains.z));
  EXPECT_TRUE(same_bits(a.grains.inv_mass, b.grains.inv_mass));
  EXPECT_TRUE(same_bits(a.springs.spring, b.springs.spring));

  auto sim = blown_bed(bed_case());
  for (int k = 0; k < 1500; ++k) sim->step();
  ASSERT_GT(sim->quiescent()->held_count(), 0u);
  Simulation next(sim->grains(), make_sim_params(off, sim->grains()));
  const Grains& g = next.grains();
  for (std::size_t i = 0; i < g.size(); ++i) {
    if (g.fixed[i]) continue;
    const real dia = 2 * g.radius[i];
    EXPECT_EQ(g.inv_mass[i], 1 / (dia * dia * dia)) << i;
  }
}

}  // namespace
