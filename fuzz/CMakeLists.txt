# libFuzzer targets (docs/reliability.md): configure with CC=clang-14 CXX=clang++-14
# -DRIPPLES_FUZZ=ON -DRIPPLES_SANITIZE=address,undefined (or `make test-fuzz`, `make fuzz`).
# Every fuzz/fuzz_<name>.cpp is a target: it defines LLVMFuzzerTestOneInput (see
# fuzz_support.hpp), its seeds are tests/data/fuzz/<name>/, its known crashers
# tests/data/fuzz/crashes/<name>/, an optional dictionary fuzz/<name>.dict.
set(RIPPLES_FUZZ_SECONDS 30 CACHE STRING "Length in seconds of each fuzz.<name> test")
# The targets behind the seal run 3 to 21 inputs a second: their short run is a smoke test, kept
# shorter so that they add about 90 s to `make test-fuzz` on 2 cores, their build included.
set(RIPPLES_FUZZ_EDIT_SECONDS 20 CACHE STRING "Length in seconds of each fuzz.<name>_edit test")

file(GLOB RIPPLES_FUZZERS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp)
foreach(src ${RIPPLES_FUZZERS})
  get_filename_component(target ${src} NAME_WE)
  string(REGEX REPLACE "^fuzz_" "" name ${target})
  add_executable(${target} ${src})
  # The readers live in these; a reader in a higher layer would need that layer here. The targets
  # behind the seal (fuzz_*_edit: h5_edits.hpp) run the entry points of `ripples run` and
  # `ripples resume` (run_case, resume_case), in ripples_run.
  target_link_libraries(${target} PRIVATE ripples_config ripples_io)
  set(seconds ${RIPPLES_FUZZ_SECONDS})
  if(name MATCHES "_edit$")
    target_link_libraries(${target} PRIVATE ripples_run)
    set(seconds ${RIPPLES_FUZZ_EDIT_SECONDS})
  endif()
  target_compile_definitions(${target} PRIVATE RIPPLES_TEST_DATA_DIR="${CMAKE_SOURCE_DIR}/tests/data")
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  # The test suite's short run: seeds and known crashers, then `seconds` of fuzzing.
  add_test(NAME fuzz.${name}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run.sh $<TARGET_FILE:${target}> ${name}
                   ${seconds} ${CMAKE_BINARY_DIR}/fuzz-work)
  math(EXPR timeout "${seconds} + 120")
  set_tests_properties(fuzz.${name} PROPERTIES LABELS fuzz TIMEOUT ${timeout})
endforeach()
