# bed45k: the DEM step on a settled bed of 45,000 grains (see bench/README.md).
add_executable(bench_bed45k bed45k.cpp)
target_link_libraries(bench_bed45k PRIVATE ripples_run ripples_parallel CLI11::CLI11)

# mpi_transport: the coupled step in transport on 1 or N ranks (bench/run_mpi.sh, docs/performance.md).
add_executable(bench_mpi_transport mpi_transport.cpp)
target_link_libraries(bench_mpi_transport PRIVATE ripples_run ripples_parallel CLI11::CLI11)
target_compile_options(bench_mpi_transport PRIVATE -Wall -Wextra)

# coupled_step: the coupled (wind) step against the DEM step in transport, and the fluid solve's
# share of it (docs/performance.md, "The coupled step").
add_executable(bench_coupled_step coupled_step.cpp)
target_link_libraries(bench_coupled_step PRIVATE ripples_run CLI11::CLI11)
target_compile_options(bench_coupled_step PRIVATE -Wall -Wextra)

# micro: Google Benchmark microbenchmarks of the contact kernel and the neighbour build
# (docs/performance.md, "Microbenchmarks"); Debian's libbenchmark-dev.
find_package(benchmark REQUIRED)
add_executable(bench_micro micro.cpp)
target_link_libraries(bench_micro PRIVATE ripples_run benchmark::benchmark)
target_compile_options(bench_micro PRIVATE -Wall -Wextra)
