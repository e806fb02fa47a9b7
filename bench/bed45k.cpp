// bed45k: the DEM step on a settled bed of 45,000 grains over L_x = 3400 d (DAC12 contacts,
// dt = 1e-3 sqrt(d/g), flat floor), the same work as bench/lammps/bed45k.in.
// Prints, as JSON lines, particle-steps per second for each requested thread count and sorting
// interval, the share of each phase of the step and the memory per grain.
//
// --tile K lays K copies of the settled bed side by side (L_x = K x 3400 d, K x 45,000 grains,
// the contact springs carried across the seams): the same settled bed at any size, to measure
// the cost against N without pouring a million grains.
#include <omp.h>
#include <sys/resource.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <filesystem>
#include <fmt/format.h>

#include "ripples/setup/params.hpp"
#include "ripples/io/run_output.hpp"
#include "ripples/setup/bed.hpp"
#include "ripples/parallel/mpi_session.hpp"
#include "ripples/parallel/slab_domain.hpp"
#include "ripples/engine/simulation.hpp"

using namespace ripples;

namespace {

// K copies of a periodic bed of length lx side by side. A spring between grains a and b is copied
// into every tile; when the pair straddles the seam (|x_a - x_b| > lx/2) the copy joins a of tile c
// to b of the next or previous tile, which is where its partner now lies.
Bed tile(const Bed& bed, real lx, std::size_t k) {
  if (k <= 1) return bed;
  const Grains& g = bed.grains;
  const std::size_t n = g.size();
  Bed out;
  out.grains.reserve(n * k);
  for (std::size_t c = 0; c < k; ++c)
    for (std::size_t i = 0; i < n; ++i)
      out.grains.add(2 * g.radius[i], g.x[i] + static_cast<real>(c) * lx, g.z[i], g.vx[i], g.vz[i], g.omega[i],
                     g.fixed[i] != 0);
  std::vector<std::size_t> where(n);
  for (std::size_t i = 0; i < n; ++i) where[g.id[i]] = i;
  const ContactSprings& s = bed.springs;
  for (std::size_t c = 0; c < k; ++c) {
    for (std::size_t q = 0; q < s.spring.size(); ++q) {
      const real xa = g.x[where[s.id_a[q]]], xb = g.x[where[s.id_b[q]]];
      const std::size_t ca = (xa < xb - lx / 2) ? (c + 1) % k : c, cb = (xb < xa - lx / 2) ? (c + 1) % k : c;
      out.springs.id_a.push_back(s.id_a[q] + ca * n);
      out.springs.id_b.push_back(s.id_b[q] + cb * n);
      out.springs.spring.push_back(s.spring[q]);
    }
    for (std::size_t q = 0; q < s.wall_spring.size(); ++q) {
      out.springs.wall_id.push_back(s.wall_id[q] + c * n);
      out.springs.wall_spring.push_back(s.wall_spring[q]);
    }
  }
  return out;
}

double max_rss_mib() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;
}

}  // namespace

int main(int argc, char** argv) {
  // Under mpirun: the slab decomposition over the ranks (each with the --threads given), the
  // line printed by rank 0 with the ranks' communication time and bytes.
  MpiSession mpi(argc, argv);
  const int ranks = world_size(), rank = world_rank();
  CLI::App app{"bed45k: DEM step throughput on a settled bed"};
  std::uint64_t grains = 45000, steps = 5000;
  std::size_t tiles = 1;
  real lx = 3400;
  std::string bed_path = "bed45k_bed.h5";
  std::vector<int> threads{1};
  std::vector<std::uint64_t> sort_every{1000};
  app.add_option("--grains", grains, "free grains of the poured bed")->capture_default_str();
  app.add_option("--lx", lx, "box length of the poured bed [d]")->capture_default_str();
  app.add_option("--tile", tiles, "copies of the bed side by side")->capture_default_str();
  app.add_option("--steps", steps, "timed steps")->capture_default_str();
  app.add_option("--bed", bed_path, "settled bed file (made and saved if missing)")->capture_default_str();
  app.add_option("--threads", threads, "thread counts to time")->capture_default_str();
  real skin = 0.2;  // LAMMPS' bed45k.in: neighbor 0.2 bin
  app.add_option("--skin", skin, "Verlet skin [d]")->capture_default_str();
  app.add_option("--sort-every", sort_every, "neighbor.sort_every values to time (0: never sort)")
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);

  Config cfg;
  cfg.domain.lx = lx;
  cfg.domain.height = 1000;
  cfg.domain.floor = FloorKind::flat;
  cfg.bed.count = grains;
  cfg.time.dt = 1e-3;
  cfg.bed.ke_per_grain_tolerance = 1e-5;
  Bed poured;
  try {
    if (std::filesystem::exists(bed_path)) {
      BedFileInfo info;
      poured.grains = load_bed(bed_path, &info, &poured.springs);
      if (poured.grains.count_free() != grains || info.lx != lx) {
        fmt::print(stderr, "{} holds another bed ({} grains, lx {}): remove it\n", bed_path,
                   poured.grains.count_free(), info.lx);
        return 2;
      }
    } else {
      fmt::print(stderr, "pouring and settling {} grains (once; saved to {})...\n", grains, bed_path);
      const auto t0 = std::chrono::steady_clock::now();
      SettleReport rep;
      poured = pour_bed(cfg, nullptr, &rep);
      const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      fmt::print(stderr, "settled in {:.1f} sqrt(d/g), {} steps, {:.1f} s\n", rep.time, rep.steps, wall);
      save_bed(bed_path, poured.grains, {lx, cfg.domain.height, "flat"}, poured.springs);
    }
  } catch (const std::exception& e) {
    fmt::print(stderr, "bench_bed45k: {} (remove {} to pour the bed again)\n", e.what(), bed_path);
    return 2;
  }
  cfg.neighbor.skin = skin;  // the timed runs (the bed was poured with the default)
  const Bed bed = tile(poured, lx, tiles);
  cfg.domain.lx = lx * static_cast<real>(tiles);
  const std::size_t n = bed.grains.size();
  for (const std::uint64_t sort : sort_every) {
    cfg.neighbor.sort_every = sort;
    const SimParams params = make_sim_params(cfg, bed.grains);
    for (int nt : threads) {
      omp_set_num_threads(nt);
      Simulation sim(bed.grains, params, bed.springs, make_domain());
      sim.run_steps(200);  // warm-up
      const std::uint64_t builds0 = sim.neighbors().build_count(), sorts0 = sim.sort_count();
      sim.time_phases(true);
      const auto t0 = std::chrono::steady_clock::now();
      sim.run_steps(steps);
      const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const PhaseTimes& ph = sim.phase_times();
      const double ps = static_cast<double>(n) * static_cast<double>(steps) / wall;
      // Several ranks: the slowest rank's wall time counts; communication per step from rank 0.
      double comm_share = 0, bytes_per_step = 0;
      if (auto* slabs = dynamic_cast<const SlabDomain*>(sim.domain())) {
        const auto& t = slabs->traffic();
        comm_share = (t.exchange_seconds + t.collective_seconds) / wall;
        bytes_per_step = static_cast<double>(t.bytes) / static_cast<double>(steps + 200);
      }
      if (rank != 0) continue;
      fmt::print("{{\"code\": \"ripples\", \"ranks\": {}, \"comm_share_rank0\": {:.4f}, \"bytes_per_step_rank0\": {:.0f}, "
                 "\"threads\": {}, \"grains\": {}, \"lx\": {}, \"skin\": {}, \"sort_every\": {}, \"steps\": {}, "
                 "\"seconds\": {:.4f}, \"particle_steps_per_s\": {:.4e}, \"neighbor_builds\": {}, \"sorts\": {}, "
                 "\"share\": {{\"integrate\": {:.4f}, \"neighbor\": {:.4f}, \"contacts\": {:.4f}}}, "
                 "\"bytes_per_grain\": {:.1f}, \"max_rss_mib\": {:.1f}}}\n",
                 ranks, comm_share, bytes_per_step, nt, n, cfg.domain.lx, skin, sort, steps, wall, ps, sim.neighbors().build_count() - builds0,
                 sim.sort_count() - sorts0, ph.integrate / wall, ph.neighbor / wall, ph.contacts / wall,
                 static_cast<double>(sim.memory_bytes()) / static_cast<double>(n), max_rss_mib());
      std::fflush(stdout);
    }
  }
  return 0;
}
