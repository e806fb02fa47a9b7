// Poured beds: volume fraction, depth against N / (phi_b L_x), sine beds, floors.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "ripples/setup/params.hpp"
#include "ripples/io/run_output.hpp"

#include "ripples/analysis/bed_profile.hpp"
#include "ripples/setup/bed.hpp"
#include "ripples/engine/simulation.hpp"

using namespace ripples;

namespace {

Config small_bed(FloorKind floor) {
  Config cfg;
  cfg.domain.lx = 60;
  cfg.domain.height = 100;
  cfg.domain.floor = floor;
  cfg.bed.count = 720;
  cfg.bed.seed = 3;
  return cfg;
}

}  // namespace

TEST(BedProfile, SphereSlabVolumeIsExact) {
  // Whole sphere, half sphere, and a thin slab through the centre: pi r^2 dz (1 - (dz/2r)^2/3).
  EXPECT_NEAR(sphere_slab_volume(0, 0.5, -1, 1), M_PI / 6, 1e-15);
  EXPECT_NEAR(sphere_slab_volume(0, 0.5, 0, 1), M_PI / 12, 1e-15);
  EXPECT_NEAR(sphere_slab_volume(0, 0.5, -0.05, 0.05), M_PI * 0.25 * 0.1 - M_PI * 0.001 / 12, 1e-15);
  EXPECT_EQ(sphere_slab_volume(0, 0.5, 0.6, 1), 0);
}

class PouredBed : public ::testing::TestWithParam<FloorKind> {};

TEST_P(PouredBed, SettlesToDocumentedVolumeFractionAndDepth) {
  const Config cfg = small_bed(GetParam());
  SettleReport rep;
  const Grains bed = pour_bed(cfg, nullptr, &rep).grains;
  ASSERT_TRUE(rep.settled);
  EXPECT_LT(rep.ke_per_grain, cfg.bed.ke_per_grain_tolerance);
  EXPECT_EQ(bed.count_free(), cfg.bed.count);
  const bool rough = GetParam() == FloorKind::rough;
  const Profile prof = volume_fraction_profile(bed, cfg.domain.lx, 0.1, 40, true);
  const BedMeasure m = measure_bed(prof, rough ? 2.5 : 1.5, 2);
  // Quasi-2D random packing of spheres of diameters in [0.8, 1.2] d with centres in one plane:
  // a disc packing of area fraction ~0.80-0.84 times (2/3) <D^3>/<D^2> = 0.69: phi_b ~ 0.55-0.58
  // Documented range (docs/beds.md): [0.52, 0.62].
  EXPECT_GT(m.phi_b, 0.52);
  EXPECT_LT(m.phi_b, 0.62);
  // The depth at phi_b/2 against the volume of all grains (floor layer included) spread at phi_b
  // over L_x * 1 d. The surface half-height and the looser layers at the floor make a difference
  // of under half a grain on 12 d: 4 %.
  const real expected = grain_volume(bed, true) / (m.phi_b * cfg.domain.lx);
  EXPECT_NEAR(m.surface, expected, 0.04 * expected) << "phi_b " << m.phi_b;
  // No grain has left the box or sunk into the floor.
  for (std::size_t i = 0; i < bed.size(); ++i) {
    EXPECT_GE(bed.x[i], 0);
    EXPECT_LT(bed.x[i], cfg.domain.lx);
    EXPECT_GT(bed.z[i], 0.3);
  }
}

INSTANTIATE_TEST_SUITE_P(Floors, PouredBed, ::testing::Values(FloorKind::rough, FloorKind::flat),
                         [](const auto& info) { return info.param == FloorKind::rough ? "rough" : "flat"; });

TEST(SineBed, SurfaceFollowsTheRequestedSine) {
  Config cfg = small_bed(FloorKind::rough);
  cfg.domain.lx = 120;
  cfg.bed.count = 1500;
  cfg.bed.shape = BedShape::sine;
  cfg.bed.amplitude = 2;
  cfg.bed.wavenumber_mode = 2;
  const Grains bed = pour_bed(cfg, nullptr, nullptr).grains;
  // Surface height per column of width 4 d: the top of the highest free grain. Project it on
  // sin and cos of k x: the sine coefficient is the amplitude, the cosine one near zero.
  const real k = 2 * M_PI * cfg.bed.wavenumber_mode / cfg.domain.lx;
  const int ncol = 30;
  std::vector<real> top(ncol, 0);
  for (std::size_t i = 0; i < bed.size(); ++i) {
    const int c = std::min(ncol - 1, static_cast<int>(bed.x[i] / (cfg.domain.lx / ncol)));
    top[c] = std::max(top[c], bed.z[i] + bed.radius[i]);
  }
  real a_sin = 0, a_cos = 0;
  for (int c = 0; c < ncol; ++c) {
    const real x = (c + 0.5) * cfg.domain.lx / ncol;
    a_sin += 2.0 / ncol * top[c] * std::sin(k * x);
    a_cos += 2.0 / ncol * top[c] * std::cos(k * x);
  }
  // The relaxation rounds the carved edges a little; the surface is rough at the grain scale
  // (+-0.5 d per column, averaged over 30 columns): 25 % on the amplitude, 0.5 d on the phase part.
  EXPECT_NEAR(a_sin, cfg.bed.amplitude, 0.25 * cfg.bed.amplitude);
  EXPECT_LT(std::fabs(a_cos), 0.5);
  // The count is close to the requested one (documented: not exact for a sine bed).
  EXPECT_NEAR(static_cast<real>(bed.count_free()), cfg.bed.count, 0.1 * cfg.bed.count);
}

namespace {
// Median displacement of the grains between two states of the same grains [d]. The median, not
// the maximum: a few small grains resting on the flat floor roll freely (the model has no rolling
// resistance) and move by a few 1e-2 d whatever the history.
// Grains are matched by id: a simulation re-sorts them (neighbor.sort_every).
real median_displacement(const Grains& a, const Grains& b, real lx) {
  std::vector<std::size_t> in_b(b.size());
  for (std::size_t j = 0; j < b.size(); ++j) in_b[b.id[j]] = j;
  std::vector<real> d(a.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    const std::size_t j = in_b[a.id[i]];
    real dx = std::fabs(a.x[i] - b.x[j]);
    dx = std::min(dx, lx - dx);
    d[i] = std::hypot(dx, a.z[i] - b.z[j]);
  }
  std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
  return d[d.size() / 2];
}
}  // namespace

// A settled bed restarted with its contact history holds better than one restarted without (every
// contact unloaded in shear, so the bed slumps until the springs load again). A bed settled to
// bed.ke_per_grain_tolerance still creeps, and how much depends on the packing: with the history,
// the median displacement over 5 sqrt(d/g) ranged over 1.3e-4 - 1.2e-3 d over 8 seeds (measured
// with two summation orders of the loads), without it 1.3e-3 - 3.7e-3 d. So the test is paired,
// over 8 packings (seeds): with the history the bed moves less in every one (were the history
// irrelevant, each seed would be a coin toss: 1/256 to pass by chance), and the medians over the
// seeds differ by more than 2x (measured 2.9x and 3.9x). (A bound of 5e-4 d on one packing, which
// this test had, failed for 4 of these 8 seeds: one packing is not a measurement.)
TEST(SavedBed, RestartWithItsContactHistoryStaysAtRest) {
  std::vector<real> held, slumped;
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    Config cfg = small_bed(FloorKind::flat);
    cfg.bed.seed = seed;
    const Bed bed = pour_bed(cfg, nullptr, nullptr);
    ASSERT_FALSE(bed.springs.empty());
    const std::string path = ::testing::TempDir() + "/restart_bed.h5";
    save_bed(path, bed.grains, {cfg.domain.lx, cfg.domain.height, "flat"}, bed.springs);
    ContactSprings springs;
    BedFileInfo info;
    Grains loaded = load_bed(path, &info, &springs);
    EXPECT_EQ(springs.spring, bed.springs.spring);
    EXPECT_EQ(springs.wall_spring, bed.springs.wall_spring);
    const SimParams params = make_sim_params(cfg, loaded);
    Simulation with(loaded, params, springs);
    Simulation without(loaded, params);
    while (with.time() < 5) {
      with.step();
      without.step();
    }
    held.push_back(median_displacement(with.grains(), loaded, cfg.domain.lx));
    slumped.push_back(median_displacement(without.grains(), loaded, cfg.domain.lx));
    std::printf("seed %llu: median displacement over 5 sqrt(d/g): %.3g d with the springs, %.3g d without\n",
                static_cast<unsigned long long>(seed), held.back(), slumped.back());
    EXPECT_LT(held.back(), slumped.back()) << "seed " << seed;
  }
  auto median = [](std::vector<real> v) {
    std::sort(v.begin(), v.end());
    return 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
  };
  EXPECT_GT(median(slumped), 2 * median(held));
}

// The poured bed's grain sizes: uniform in [diameter_min, diameter_max] (Kolmogorov-Smirnov
// against the uniform law: at 720 grains the 1 % critical value is 1.63 / sqrt(720) = 0.061), or
// all of one size with distribution = "mono".
TEST(PouredBed, GrainSizesFollowTheDistribution) {
  Config cfg = small_bed(FloorKind::rough);
  cfg.grain_size.diameter_min = 0.7;
  cfg.grain_size.diameter_max = 1.3;
  const Grains bed = pour_bed(cfg, nullptr, nullptr).grains;
  std::vector<real> d, floor;
  for (std::size_t i = 0; i < bed.size(); ++i) (bed.fixed[i] ? floor : d).push_back(bed.diameter(i));
  ASSERT_EQ(d.size(), cfg.bed.count);
  std::sort(d.begin(), d.end());
  EXPECT_GE(d.front(), 0.7);
  EXPECT_LE(d.back(), 1.3);
  real ks = 0;
  for (std::size_t k = 0; k < d.size(); ++k) {
    const real f = (d[k] - 0.7) / 0.6, n = static_cast<real>(d.size());
    ks = std::max({ks, std::fabs(f - static_cast<real>(k) / n), std::fabs(f - static_cast<real>(k + 1) / n)});
  }
  std::printf("poured bed: KS distance %.4f of the uniform law (720 grains)\n", ks);
  EXPECT_LT(ks, 1.63 / std::sqrt(720.0));
  // The rough floor: glued grains of the same distribution side by side on the wall, as many as
  // make a chain within half a grain of L_x (their spacing is then scaled to close it).
  ASSERT_FALSE(floor.empty());
  real chain = 0;
  for (real f : floor) {
    chain += f;
    EXPECT_GE(f, 0.7);
    EXPECT_LE(f, 1.3);
  }
  EXPECT_NEAR(chain, cfg.domain.lx, 0.5 * 1.3);
  for (std::size_t i = 0; i < bed.size(); ++i)
    if (bed.fixed[i]) EXPECT_NEAR(bed.z[i], bed.radius[i], 1e-12) << "floor grain " << i << " off the wall";

  cfg.grain_size.distribution = "mono";
  cfg.grain_size.diameter_min = cfg.grain_size.diameter_max = 0.9;
  const Grains mono = pour_bed(cfg, nullptr, nullptr).grains;
  for (std::size_t i = 0; i < mono.size(); ++i) EXPECT_EQ(mono.diameter(i), 0.9) << i;
}
