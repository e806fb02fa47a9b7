// mpi_transport: the coupled step of a case in steady transport, on one rank or decomposed over
// the ranks of mpirun (parallel/slab_domain), from a saved transport state (a run's
// final_bed.h5): simulated time per wall second, the ranks' communication and the grains that
// crossed slab faces. The engine alone: no diagnostics, no outputs.
//   [mpirun -np N] bench_mpi_transport --case cases/paper_emergence_u3.toml --state STATE.h5
// Prints one JSON line (rank 0).
#include <omp.h>
#include <CLI/CLI.hpp>
#include <chrono>
#include <fmt/format.h>

#include "ripples/analysis/transport.hpp"
#include "ripples/config/config.hpp"
#include "ripples/io/run_output.hpp"
#include "ripples/parallel/mpi_session.hpp"
#include "ripples/parallel/slab_domain.hpp"
#include "ripples/run/run.hpp"
#include "ripples/setup/params.hpp"

using namespace ripples;

int main(int argc, char** argv) {
  MpiSession mpi(argc, argv);
  const int ranks = world_size(), rank = world_rank();
  CLI::App app{"mpi_transport: the coupled step in transport on 1 or N ranks"};
  std::string case_path, state_path;
  double warm = 8, timed = 5;
  int threads = 1;
  app.add_option("--case", case_path, "case file (TOML)")->required();
  app.add_option("--state", state_path, "saved transport state of the case (a run's final_bed.h5)")->required();
  app.add_option("--warm", warm, "wind time before the timing [sqrt(d/g)] (the wind starts anew: T_avg is 4)")
      ->capture_default_str();
  app.add_option("--time", timed, "timed simulated time [sqrt(d/g)]")->capture_default_str();
  app.add_option("--threads", threads, "OpenMP threads per rank")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  omp_set_num_threads(threads);
  try {
    Config cfg = load_config_file(case_path);
    cfg.wind.spin_up_time = 0;  // the state is in transport already: the target wind from the start
    cfg.wind.ramp_time = 0;
    BedFileInfo info;
    ContactSprings springs;
    Grains g = load_bed(state_path, &info, &springs);
    const SimParams params = make_sim_params(cfg, g);
    const BedMeasure measure = initial_bed_measure(cfg, g);
    const std::size_t n = g.size();
    Simulation sim(std::move(g), params, springs, make_domain());
    sim.enable_wind(wind_settings(cfg.wind), measure.phi_b, measure.surface);
    while (sim.time() < warm) sim.step();
    const auto* slabs = dynamic_cast<const SlabDomain*>(sim.domain());
    const SlabDomain::Traffic before = slabs ? slabs->traffic() : SlabDomain::Traffic{};
    const std::uint64_t steps0 = sim.step_count(), builds0 = sim.neighbors().build_count();
    const double t0 = sim.time();
    // q_s of every grain (a collective with a domain), before and after the timing: in transport
    auto flux = [&] {
      const Grains all = sim.domain() ? sim.domain()->gather(sim.grains()) : sim.grains();
      return sediment_flux(all, cfg.domain.lx, sim.wind()->phi_b());
    };
    const double q0 = flux();
    const auto w0 = std::chrono::steady_clock::now();
    while (sim.time() < t0 + timed) sim.step();
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
    const auto steps = static_cast<double>(sim.step_count() - steps0);
    const double q1 = flux();
    SlabDomain::Traffic after = slabs ? slabs->traffic() : SlabDomain::Traffic{};
    const double comm = (after.exchange_seconds - before.exchange_seconds) + (after.collective_seconds - before.collective_seconds);
    const double crossed = static_cast<double>((after.from_left + after.from_right) - (before.from_left + before.from_right));
    if (rank == 0)
      fmt::print("{{\"code\": \"ripples\", \"case\": \"{}\", \"ranks\": {}, \"threads\": {}, \"grains\": {}, \"steps\": {}, "
                 "\"seconds\": {:.3f}, \"sim_time_per_s\": {:.4f}, \"particle_steps_per_s\": {:.4e}, "
                 "\"neighbor_builds\": {}, \"comm_share_rank0\": {:.4f}, \"bytes_per_step_rank0\": {:.0f}, "
                 "\"grains_in_per_build_rank0\": {:.2f}, \"q_s\": [{:.3f}, {:.3f}]}}\n",
                 case_path, ranks, threads, n, steps, wall, (sim.time() - t0) / wall,
                 static_cast<double>(n) * steps / wall, sim.neighbors().build_count() - builds0, comm / wall,
                 static_cast<double>(after.bytes - before.bytes) / steps,
                 crossed / std::max<double>(1, static_cast<double>(sim.neighbors().build_count() - builds0)), q0, q1);
  } catch (const std::exception& e) {
    fmt::print(stderr, "bench_mpi_transport: {}\n", e.what());
    abort_all(2);
  }
  return 0;
}
