// bed45k: the DEM step on a settled bed of 45,000 grains over L_x = 3400 d (DAC12 contacts,
// dt = 1e-3 sqrt(d/g), flat floor), the same work as ../shared/bench/lammps/bed45k.in.
// Prints particle-steps per second for each requested thread count, as JSON lines.
#include <omp.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <filesystem>
#include <fmt/format.h>

#include "ripples/io/run_output.hpp"
#include "ripples/setup/bed.hpp"
#include "ripples/sim/simulation.hpp"

using namespace ripples;

int main(int argc, char** argv) {
  CLI::App app{"bed45k: DEM step throughput on a settled bed"};
  std::uint64_t grains = 45000, steps = 5000;
  real lx = 3400;
  std::string bed_path = "bed45k_bed.h5";
  std::vector<int> threads{1};
  app.add_option("--grains", grains, "free grains")->capture_default_str();
  app.add_option("--lx", lx, "box length [d]")->capture_default_str();
  app.add_option("--steps", steps, "timed steps")->capture_default_str();
  app.add_option("--bed", bed_path, "settled bed file (made and saved if missing)")->capture_default_str();
  app.add_option("--threads", threads, "thread counts to time")->capture_default_str();
  CLI11_PARSE(app, argc, argv);

  Config cfg;
  cfg.domain.lx = lx;
  cfg.domain.height = 1000;
  cfg.domain.floor = FloorKind::flat;
  cfg.bed.count = grains;
  cfg.time.dt = 1e-3;
  cfg.bed.ke_per_grain_tolerance = 1e-5;
  Bed poured;
  Grains& bed = poured.grains;
  if (std::filesystem::exists(bed_path)) {
    BedFileInfo info;
    bed = load_bed(bed_path, &info, &poured.springs);
    if (bed.count_free() != grains || info.lx != lx) {
      fmt::print(stderr, "{} holds another bed ({} grains, lx {}): remove it\n", bed_path, bed.count_free(), info.lx);
      return 2;
    }
  } else {
    fmt::print(stderr, "pouring and settling {} grains (once; saved to {})...\n", grains, bed_path);
    const auto t0 = std::chrono::steady_clock::now();
    SettleReport rep;
    poured = pour_bed(cfg, nullptr, &rep);
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    fmt::print(stderr, "settled in {:.1f} sqrt(d/g), {} steps, {:.1f} s\n", rep.time, rep.steps, wall);
    save_bed(bed_path, bed, {lx, cfg.domain.height, "flat"}, poured.springs);
  }
  const SimParams params = make_sim_params(cfg, bed);
  for (int nt : threads) {
    omp_set_num_threads(nt);
    Simulation sim(bed, params, poured.springs);
    sim.run_steps(200);  // warm-up
    const std::uint64_t builds0 = sim.neighbors().build_count();
    const auto t0 = std::chrono::steady_clock::now();
    sim.run_steps(steps);
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double ps = static_cast<double>(bed.size()) * static_cast<double>(steps) / wall;
    fmt::print("{{\"code\": \"ripples\", \"threads\": {}, \"grains\": {}, \"steps\": {}, \"seconds\": {:.4f}, "
               "\"particle_steps_per_s\": {:.4e}, \"neighbor_builds\": {}}}\n",
               nt, bed.size(), steps, wall, ps, sim.neighbors().build_count() - builds0);
  }
  return 0;
}
