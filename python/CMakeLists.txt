# The Python package `ripples` (docs/python.md): the compiled module ripples._ripples (python/src/)
# and the package's Python modules (python/ripples/), put together in build/python/ripples so that
# `PYTHONPATH=build/python /usr/bin/python3 -c "import ripples"` works after `make build`.
# Debian's own interpreter: pybind11 computes the module's suffix and include paths from it.
set(PYTHON_EXECUTABLE ${RIPPLES_PYTHON_EXECUTABLE} CACHE FILEPATH "The Python the module is built for" FORCE)
find_package(pybind11 CONFIG REQUIRED)

set(RIPPLES_PYTHON_DIR ${CMAKE_BINARY_DIR}/python)
pybind11_add_module(_ripples MODULE NO_EXTRAS src/module.cpp src/config.cpp src/runs.cpp src/analysis.cpp)
target_link_libraries(_ripples PRIVATE ripples_studies)
target_compile_options(_ripples PRIVATE -Wall -Wextra)
# The executable the studies start for each run (sweeps, threshold, dispersion).
target_compile_definitions(_ripples PRIVATE RIPPLES_EXECUTABLE_PATH="$<TARGET_FILE:ripples>")
set_target_properties(_ripples PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${RIPPLES_PYTHON_DIR}/ripples)
add_dependencies(_ripples ripples)

# The package's modules, linked (not copied) into the build tree: an edit shows at once; a new
# file shows after the next configure (every `make build` configures).
file(MAKE_DIRECTORY ${RIPPLES_PYTHON_DIR}/ripples)
file(GLOB RIPPLES_PY_ENTRIES CONFIGURE_DEPENDS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}/ripples
     ${CMAKE_CURRENT_SOURCE_DIR}/ripples/*)
foreach(entry ${RIPPLES_PY_ENTRIES})
  if(NOT entry MATCHES "__pycache__")
    file(CREATE_LINK ${CMAKE_CURRENT_SOURCE_DIR}/ripples/${entry} ${RIPPLES_PYTHON_DIR}/ripples/${entry} SYMBOLIC)
  endif()
endforeach()

if(RIPPLES_TESTS)
  # The Python tests (python/tests/, pytest from Debian's python3-pytest), with this build's package
  # and executable.
  add_test(NAME python.pytest
           COMMAND ${RIPPLES_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties(python.pytest PROPERTIES LABELS python TIMEOUT 600
    ENVIRONMENT "PYTHONPATH=${RIPPLES_PYTHON_DIR};RIPPLES_EXECUTABLE=$<TARGET_FILE:ripples>;PYTHONDONTWRITEBYTECODE=1")
endif()
