# One static library per folder of src/ripples, so that each part builds and tests on its own.
function(ripples_component name)
  cmake_parse_arguments(ARG "" "" "DIRS;DEPS" ${ARGN})
  set(srcs)
  foreach(dir ${ARG_DIRS})
    file(GLOB dir_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/ripples/${dir}/*.cpp)
    list(APPEND srcs ${dir_srcs})
  endforeach()
  if(NOT srcs)  # a component with only headers so far
    set(empty ${CMAKE_CURRENT_BINARY_DIR}/${name}_empty.cpp)
    file(WRITE ${empty} "")
    set(srcs ${empty})
  endif()
  add_library(${name} STATIC ${srcs})
  target_include_directories(${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/generated)
  target_compile_features(${name} PUBLIC cxx_std_20)
  target_compile_options(${name} PRIVATE -Wall -Wextra -Wpedantic)
  if(RIPPLES_NATIVE)
    target_compile_options(${name} PRIVATE -march=native)
  endif()
  target_link_libraries(${name} PUBLIC ${ARG_DEPS})
endfunction()

ripples_component(ripples_core DIRS core)
ripples_component(ripples_config DIRS config DEPS ripples_core PkgConfig::TOMLPP fmt::fmt)
# SHA-256 of the sealed beds and checkpoints (io/sealed_file.cpp); libhdf5-dev depends on libssl-dev.
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
ripples_component(ripples_io DIRS io DEPS ripples_core hdf5::hdf5 fmt::fmt OpenSSL::Crypto)
pkg_check_modules(FFTW3 REQUIRED IMPORTED_TARGET fftw3)  # bed-profile analysis (analysis/bed_analysis)
set(ENGINE_DEPS ripples_core ripples_config ripples_io fmt::fmt PkgConfig::FFTW3)
if(RIPPLES_OPENMP)
  list(APPEND ENGINE_DEPS OpenMP::OpenMP_CXX)
endif()
if(RIPPLES_MPI)
  list(APPEND ENGINE_DEPS MPI::MPI_CXX)
endif()
ripples_component(ripples_engine DIRS neighbor dem fluid analysis setup sim DEPS ${ENGINE_DEPS})
# run.cpp, run_output.cpp and checkpoint.cpp include the version header, made at every build.
add_dependencies(ripples_io ripples_version)
add_dependencies(ripples_engine ripples_version)
# The contact kernel, the first half step and the fluid forces below the column are cloned for AVX-512 and AVX2 (core/clones.hpp):
# no contraction into FMA there, so that every clone gives the plain x86-64 code's numbers bit for
# bit. (-fno-trapping-math lets GCC compute both sides of a select: the law's, the gravity's
# division by an inverse mass that is 0 for a fixed grain.)
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/ripples/dem/contacts.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/ripples/dem/integrator.cpp ${CMAKE_CURRENT_SOURCE_DIR}/ripples/fluid/wind.cpp
  PROPERTIES COMPILE_OPTIONS
  "-ffp-contract=off;-fno-math-errno;-fno-trapping-math")

add_executable(ripples app/main.cpp)
target_link_libraries(ripples PRIVATE ripples_engine CLI11::CLI11)
target_compile_options(ripples PRIVATE -Wall -Wextra)
