# One static library per folder of src/ripples (a layer), its dependencies pointing one way
# (exactly: the LAYERS arguments below; ARCHITECTURE.md draws them):
#
#   core <- {physics, io, neighbor};  physics + neighbor <- dem;  physics + io <- fluid;
#   dem + fluid <- engine <- parallel;  physics <- config;  physics + io <- analysis;
#   engine + analysis + config <- setup <- run <- studies <- app
#
# CMake enforces it: a layer compiles against an include tree of its own,
# build/layers/NAME/ripples/, that holds links to its own folder and to the folders of the layers
# below it only, so that a wrong include ("ripples/run/..." from dem/) fails to build with "No
# such file". A layer's tree is also the one its users see through it.
set(RIPPLES_LAYER_ROOT ${CMAKE_BINARY_DIR}/layers)

# ripples_layer(NAME LAYERS below... DEPS external targets...): the library ripples_NAME from
# src/ripples/NAME/*.cpp.
function(ripples_layer name)
  cmake_parse_arguments(ARG "" "" "LAYERS;DEPS" ${ARGN})
  # The folders it may include: its own and, transitively, those of the layers below it.
  set(sees ${name})
  foreach(below ${ARG_LAYERS})
    get_property(below_sees GLOBAL PROPERTY RIPPLES_SEES_${below})
    if(NOT below_sees)
      message(FATAL_ERROR "layer ${name}: the layer ${below} must be declared before it")
    endif()
    list(APPEND sees ${below_sees})
  endforeach()
  list(REMOVE_DUPLICATES sees)
  set_property(GLOBAL PROPERTY RIPPLES_SEES_${name} ${sees})
  set(tree ${RIPPLES_LAYER_ROOT}/${name})
  file(REMOVE_RECURSE ${tree})
  file(MAKE_DIRECTORY ${tree}/ripples)
  foreach(dir ${sees})
    file(CREATE_LINK ${CMAKE_CURRENT_SOURCE_DIR}/ripples/${dir} ${tree}/ripples/${dir} SYMBOLIC)
  endforeach()

  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/ripples/${name}/*.cpp)
  if(NOT srcs)  # a layer of headers only
    set(empty ${CMAKE_CURRENT_BINARY_DIR}/ripples_${name}_empty.cpp)
    file(WRITE ${empty} "")
    set(srcs ${empty})
  endif()
  add_library(ripples_${name} STATIC ${srcs})
  target_include_directories(ripples_${name} PUBLIC ${tree} ${CMAKE_BINARY_DIR}/generated)
  target_compile_features(ripples_${name} PUBLIC cxx_std_20)
  target_compile_options(ripples_${name} PRIVATE -Wall -Wextra -Wpedantic)
  if(RIPPLES_NATIVE)
    target_compile_options(ripples_${name} PRIVATE -march=native)
  endif()
  set(libs)
  foreach(below ${ARG_LAYERS})
    list(APPEND libs ripples_${below})
  endforeach()
  target_link_libraries(ripples_${name} PUBLIC ${libs} ${ARG_DEPS})
  add_dependencies(ripples_${name} ripples_version)  # the version header, made at every build
endfunction()

set(CORE_DEPS fmt::fmt)
if(RIPPLES_OPENMP)
  list(APPEND CORE_DEPS OpenMP::OpenMP_CXX)
endif()
# SHA-256 of the sealed beds and checkpoints (io/sealed_file.cpp); libhdf5-dev depends on libssl-dev.
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
pkg_check_modules(FFTW3 REQUIRED IMPORTED_TARGET fftw3)  # bed-profile analysis (analysis/bed_analysis)

ripples_layer(core DEPS ${CORE_DEPS})                  # grains, box, threads, SIMD clones
ripples_layer(physics LAYERS core)                     # the laws, pure header functions
ripples_layer(io LAYERS core DEPS hdf5::hdf5 OpenSSL::Crypto)  # HDF5 files, checkpoints, sealing
ripples_layer(neighbor LAYERS core)                    # cell grid and Verlet list
ripples_layer(dem LAYERS physics neighbor)             # contacts and the integrator
ripples_layer(fluid LAYERS physics io)                 # the wind and its coupling
ripples_layer(engine LAYERS dem fluid io)              # Simulation: the state and the step
set(PARALLEL_DEPS)
if(RIPPLES_MPI)
  set(PARALLEL_DEPS MPI::MPI_CXX)
endif()
ripples_layer(parallel LAYERS engine DEPS ${PARALLEL_DEPS})  # MPI: the slab domain decomposition
if(RIPPLES_MPI)
  target_compile_definitions(ripples_parallel PUBLIC RIPPLES_WITH_MPI=1)
else()
  target_compile_definitions(ripples_parallel PUBLIC RIPPLES_WITH_MPI=0)
endif()
ripples_layer(config LAYERS physics DEPS PkgConfig::TOMLPP)  # the case's parameters
ripples_layer(analysis LAYERS physics io DEPS PkgConfig::FFTW3)  # measurements and fits
ripples_layer(setup LAYERS engine analysis config)     # initial grains; Config -> engine parameters
ripples_layer(run LAYERS setup parallel)               # the driver, faults, progress, recorders
ripples_layer(studies LAYERS run)                      # sweeps, threshold, dispersion

# The contact kernel, the first half step and the fluid forces below the column are cloned for AVX-512 and AVX2 (core/clones.hpp):
# no contraction into FMA there, so that every clone gives the plain x86-64 code's numbers bit for
# bit. (-fno-trapping-math lets GCC compute both sides of a select: the law's, the gravity's
# division by an inverse mass that is 0 for a fixed grain.)
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/ripples/dem/contacts.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/ripples/dem/integrator.cpp ${CMAKE_CURRENT_SOURCE_DIR}/ripples/fluid/wind.cpp
  PROPERTIES COMPILE_OPTIONS
  "-ffp-contract=off;-fno-math-errno;-fno-trapping-math")

add_executable(ripples app/main.cpp)
target_link_libraries(ripples PRIVATE ripples_studies ripples_parallel CLI11::CLI11)
target_compile_options(ripples PRIVATE -Wall -Wextra)
