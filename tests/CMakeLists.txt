find_package(GTest REQUIRED)
include(GoogleTest)

# Every tests/<layer>/test_*.cpp is one GoogleTest executable. tests/config and tests/io link only
# their component; every other layer links the top layer (studies), and so all of them.
file(GLOB_RECURSE RIPPLES_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/test_*.cpp)
foreach(src ${RIPPLES_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  get_filename_component(dir ${src} DIRECTORY)
  get_filename_component(layer ${dir} NAME)
  if(layer STREQUAL "config")
    set(lib ripples_config)
  elseif(layer STREQUAL "io")
    set(lib ripples_io)
  else()
    set(lib ripples_studies)
  endif()
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE ${lib} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE RIPPLES_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 LABELS ${layer})
endforeach()

# Command-line tests: scripts run against the built executable.
file(GLOB RIPPLES_CLI_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.sh)
foreach(script ${RIPPLES_CLI_TESTS})
  get_filename_component(name ${script} NAME_WE)
  add_test(NAME cli.${name} COMMAND bash ${script} $<TARGET_FILE:ripples> ${CMAKE_CURRENT_SOURCE_DIR}/data)
  set_tests_properties(cli.${name} PROPERTIES TIMEOUT 600 LABELS cli)
endforeach()

# The MPI decomposition against the serial engine, on 1 to 4 ranks (--oversubscribe: more ranks
# than cores). OpenMPI refuses to start as root unless told it may (containers, CI).
if(RIPPLES_MPI)
  foreach(prog trajectories restart sticking)
    add_executable(mpi_${prog} ${CMAKE_CURRENT_SOURCE_DIR}/mpi/mpi_${prog}.cpp)
    target_link_libraries(mpi_${prog} PRIVATE ripples_parallel)
    foreach(np 1 2 3 4)
      add_test(NAME mpi.${prog}_np${np}
               COMMAND ${MPIEXEC_EXECUTABLE} --oversubscribe ${MPIEXEC_NUMPROC_FLAG} ${np} $<TARGET_FILE:mpi_${prog}>
                       ${CMAKE_CURRENT_BINARY_DIR})
      set_tests_properties(mpi.${prog}_np${np} PROPERTIES TIMEOUT 300 LABELS mpi
        ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMP_NUM_THREADS=1")
    endforeach()
  endforeach()
endif()
if(RIPPLES_MPI)
  foreach(np 2 4)
    add_test(NAME mpi.trajectories_skins_np${np}
             COMMAND ${MPIEXEC_EXECUTABLE} --oversubscribe ${MPIEXEC_NUMPROC_FLAG} ${np} $<TARGET_FILE:mpi_trajectories> skins)
    set_tests_properties(mpi.trajectories_skins_np${np} PROPERTIES TIMEOUT 300 LABELS mpi
      ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMP_NUM_THREADS=1")
  endforeach()
  foreach(np 2 3 4)
    add_test(NAME mpi.trajectories_rebalance_np${np}
             COMMAND ${MPIEXEC_EXECUTABLE} --oversubscribe ${MPIEXEC_NUMPROC_FLAG} ${np} $<TARGET_FILE:mpi_trajectories> rebalance)
    set_tests_properties(mpi.trajectories_rebalance_np${np} PROPERTIES TIMEOUT 300 LABELS mpi
      ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMP_NUM_THREADS=1")
  endforeach()
  add_executable(mpi_failures ${CMAKE_CURRENT_SOURCE_DIR}/mpi/mpi_failures.cpp)
  target_link_libraries(mpi_failures PRIVATE ripples_parallel)
  foreach(np 2 4)
    add_test(NAME mpi.too_many_ranks_np${np}
             COMMAND ${MPIEXEC_EXECUTABLE} --oversubscribe ${MPIEXEC_NUMPROC_FLAG} ${np} $<TARGET_FILE:mpi_failures> too_many_ranks)
    set_tests_properties(mpi.too_many_ranks_np${np} PROPERTIES TIMEOUT 60 LABELS mpi
      PASS_REGULAR_EXPRESSION "refused: the box is too short for ${np} ranks.*allows at most"
      ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMP_NUM_THREADS=1")
    # mpirun's exit code is the dead rank's; a hang fails on the timeout.
    add_test(NAME mpi.rank_dies_np${np}
             COMMAND bash -c "$0 --oversubscribe ${MPIEXEC_NUMPROC_FLAG} ${np} $1 rank_dies; test $? = 3"
                     ${MPIEXEC_EXECUTABLE} $<TARGET_FILE:mpi_failures>)
    set_tests_properties(mpi.rank_dies_np${np} PROPERTIES TIMEOUT 60 LABELS mpi
      ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMP_NUM_THREADS=1")
  endforeach()
  # `ripples run` and `ripples resume` on 1-4 ranks against the serial run; restarts across rank
  # counts, signals, faults and bad input stopping every rank; the studies refusing ranks.
  add_test(NAME mpi.run_commands
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mpi/run_commands.sh $<TARGET_FILE:ripples>
                   ${CMAKE_CURRENT_SOURCE_DIR}/data ${MPIEXEC_EXECUTABLE})
  set_tests_properties(mpi.run_commands PROPERTIES TIMEOUT 300 LABELS mpi
    ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1")
  # q_s over 40 sqrt(d/g) on 2 ranks against the serial run, errors from 8 independent beds.
  add_test(NAME mpi.long_horizon_q_s
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mpi/long_horizon.sh $<TARGET_FILE:ripples>
                   ${CMAKE_CURRENT_SOURCE_DIR}/data ${MPIEXEC_EXECUTABLE})
  set_tests_properties(mpi.long_horizon_q_s PROPERTIES TIMEOUT 600 LABELS mpi
    ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1")
endif()
