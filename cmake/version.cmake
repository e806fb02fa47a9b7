# Writes the version header from cmake/version.hpp.in at every build (target ripples_version), so
# that run files and checkpoints name the commit the binary was built from, not the one CMake was
# configured at: git_hash is the short commit, with "-dirty" when tracked files differ from it
# ("unknown" without git). configure_file rewrites the header only when its text changes, so an
# unchanged commit rebuilds nothing.
#   cmake -DSRC=<source dir> -DDST=<header> -DPROJECT_VERSION=<x.y.z> -P cmake/version.cmake
execute_process(COMMAND git rev-parse --short=7 HEAD WORKING_DIRECTORY ${SRC}
                OUTPUT_VARIABLE RIPPLES_GIT_HASH OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET RESULT_VARIABLE rc)
if(NOT rc EQUAL 0 OR NOT RIPPLES_GIT_HASH)
  set(RIPPLES_GIT_HASH "unknown")
else()
  execute_process(COMMAND git update-index -q --refresh WORKING_DIRECTORY ${SRC} OUTPUT_QUIET ERROR_QUIET)
  execute_process(COMMAND git diff-index --quiet HEAD -- WORKING_DIRECTORY ${SRC} RESULT_VARIABLE dirty
                  OUTPUT_QUIET ERROR_QUIET)
  if(NOT dirty EQUAL 0)
    set(RIPPLES_GIT_HASH "${RIPPLES_GIT_HASH}-dirty")
  endif()
endif()
configure_file(${SRC}/cmake/version.hpp.in ${DST} @ONLY)
