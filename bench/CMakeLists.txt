# bed45k: the DEM step on a settled bed of 45,000 grains (see bench/README.md).
add_executable(bench_bed45k bed45k.cpp)
target_link_libraries(bench_bed45k PRIVATE ripples_engine CLI11::CLI11)
