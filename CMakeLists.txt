cmake_minimum_required(VERSION 3.25)
project(ripples VERSION 0.1.0 LANGUAGES C CXX)

option(RIPPLES_OPENMP "Build with OpenMP threading" ON)
option(RIPPLES_MPI "Build with MPI: slab domain decomposition over ranks (parallel/)" ON)
option(RIPPLES_CUDA "Build the CUDA backend (not implemented yet)" OFF)
option(RIPPLES_TESTS "Build the test suite" ON)
option(RIPPLES_BENCHMARKS "Build the benchmarks" ON)
option(RIPPLES_NATIVE "Tune for the build machine (-march=native)" OFF)
# The Python package (python/, docs/python.md); off in the sanitizer and fuzzing trees, whose
# instrumented code Debian's python3 cannot load without preloading the runtimes.
option(RIPPLES_PYTHON "Build the Python module (pybind11)" ON)
set(RIPPLES_PYTHON_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python the module is built for and tested with")
# Sanitizers on every target, compile and link: "address,undefined" or "thread" (docs/reliability.md).
set(RIPPLES_SANITIZE "" CACHE STRING "Sanitizers for every target: address,undefined | thread | empty")
option(RIPPLES_FUZZ "Build the libFuzzer targets in fuzz/ (clang only)" OFF)
# real = float instead of double everywhere (the float-against-double measurement of
# docs/performance.md; not a supported configuration).
option(RIPPLES_SINGLE_PRECISION "Build with real = float (measurement only)" OFF)
if(RIPPLES_SINGLE_PRECISION)
  add_compile_definitions(RIPPLES_SINGLE_PRECISION)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_package(PkgConfig REQUIRED)
pkg_check_modules(TOMLPP REQUIRED IMPORTED_TARGET tomlplusplus)
find_package(CLI11 CONFIG REQUIRED)
find_package(fmt REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
if(RIPPLES_OPENMP)
  find_package(OpenMP REQUIRED)
endif()
if(RIPPLES_MPI)
  find_package(MPI REQUIRED COMPONENTS CXX)
endif()
if(RIPPLES_CUDA)
  enable_language(CUDA)
  message(WARNING "RIPPLES_CUDA: the CUDA backend is not implemented yet; the physics headers are CUDA-callable.")
endif()

if(RIPPLES_SANITIZE)
  if(RIPPLES_SANITIZE MATCHES "thread" AND RIPPLES_SANITIZE MATCHES "address")
    message(FATAL_ERROR "RIPPLES_SANITIZE: thread cannot be combined with address")
  endif()
  set(RIPPLES_SANITIZE_FLAGS -fsanitize=${RIPPLES_SANITIZE} -fno-omit-frame-pointer)
  if(RIPPLES_SANITIZE MATCHES "undefined")
    list(APPEND RIPPLES_SANITIZE_FLAGS -fno-sanitize-recover=all)  # a UBSan report fails the test
    if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
      list(APPEND RIPPLES_SANITIZE_FLAGS -fsanitize=float-cast-overflow)  # in clang's "undefined" already
    endif()
  endif()
  add_compile_options(${RIPPLES_SANITIZE_FLAGS} -g1)  # -g1: file and line in the reports
  add_link_options(${RIPPLES_SANITIZE_FLAGS})
endif()
if(RIPPLES_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "RIPPLES_FUZZ needs clang (libFuzzer): CC=clang-14 CXX=clang++-14")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)  # coverage for every library; fuzz/ links libFuzzer
endif()

if(RIPPLES_SANITIZE OR RIPPLES_FUZZ)
  set(RIPPLES_PYTHON OFF)
endif()
if(RIPPLES_PYTHON)
  # The libraries go into the module too: position-independent code, with calls between them
  # still bound at link time as in the executable (no semantic interposition).
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
  add_compile_options(-fno-semantic-interposition)
endif()

# Version and git hash in a generated header, rewritten at every build (cmake/version.cmake).
set(RIPPLES_VERSION_HEADER ${CMAKE_BINARY_DIR}/generated/ripples/version.hpp)
set(RIPPLES_VERSION_COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_SOURCE_DIR} -DDST=${RIPPLES_VERSION_HEADER}
    -DPROJECT_VERSION=${PROJECT_VERSION} -P ${CMAKE_SOURCE_DIR}/cmake/version.cmake)
execute_process(COMMAND ${RIPPLES_VERSION_COMMAND})  # at configure time too: the header exists from the start
add_custom_target(ripples_version COMMAND ${RIPPLES_VERSION_COMMAND} BYPRODUCTS ${RIPPLES_VERSION_HEADER}
                  COMMENT "ripples version header" VERBATIM)

add_subdirectory(src)
if(RIPPLES_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(RIPPLES_PYTHON)
  add_subdirectory(python)
endif()
if(RIPPLES_BENCHMARKS)
  add_subdirectory(bench)
endif()
if(RIPPLES_FUZZ)
  enable_testing()
  add_subdirectory(fuzz)
endif()

find_program(CLANG_FORMAT clang-format)
if(CLANG_FORMAT)
  file(GLOB_RECURSE RIPPLES_ALL_SOURCES ${CMAKE_SOURCE_DIR}/src/*.cpp ${CMAKE_SOURCE_DIR}/src/*.hpp
       ${CMAKE_SOURCE_DIR}/tests/*.cpp ${CMAKE_SOURCE_DIR}/tests/*.hpp ${CMAKE_SOURCE_DIR}/bench/*.cpp)
  add_custom_target(format COMMAND ${CLANG_FORMAT} -i ${RIPPLES_ALL_SOURCES} COMMENT "clang-format")
endif()
