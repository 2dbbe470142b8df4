# Build-time script (POST_BUILD of each Catch2 test executable, tests/CMakeLists.txt): gives the
# CTest tests that catch_discover_tests made from TEST_EXECUTABLE the CTest LABELS of their Catch2
# tags. A test case tagged "[label:NAME]" gets the label NAME, for each NAME in LABELS; the result
# is a CTest include file (CTEST_FILE) of set_tests_properties calls, read after Catch2's own.
#   -D TEST_EXECUTABLE=... -D TEST_PREFIX=... -D LABELS=slow,statistical,lammps -D CTEST_FILE=...
string(REPLACE "," ";" LABELS "${LABELS}")
# CTest lists split at ";", so a Catch2 name with one becomes two tests that match nothing and
# pass without running; a name starting with "-" is read as an option. Both fail the build.
execute_process(COMMAND "${TEST_EXECUTABLE}" --list-test-names-only OUTPUT_VARIABLE all_names RESULT_VARIABLE result)
if(result LESS 0)
  message(FATAL_ERROR "${TEST_EXECUTABLE} --list-test-names-only failed: ${result}")
endif()
string(REGEX MATCHALL "[^\n]*;[^\n]*" with_semicolon "${all_names}")
string(REGEX MATCHALL "(^|\n)-[^\n]*" with_dash "${all_names}")
if(with_semicolon OR with_dash)
  string(REPLACE ";" "\\;" shown "${with_semicolon}${with_dash}")
  message(FATAL_ERROR "${TEST_EXECUTABLE}: test case names with ';' or a leading '-' cannot run under CTest: ${shown}")
endif()
set(script "")
set(labelled "")
foreach(label IN LISTS LABELS)
  execute_process(COMMAND "${TEST_EXECUTABLE}" "[label:${label}]" --list-test-names-only
                  OUTPUT_VARIABLE output RESULT_VARIABLE result)
  if(result LESS 0)
    message(FATAL_ERROR "${TEST_EXECUTABLE} [label:${label}] --list-test-names-only failed: ${result}")
  endif()
  string(REPLACE "\n" ";" names "${output}")
  foreach(name IN LISTS names)
    if(name MATCHES "^[ \t]*$")
      continue()
    endif()
    string(SHA1 key "${name}")
    if(NOT DEFINED labels_${key})
      list(APPEND labelled "${name}")
    endif()
    list(APPEND labels_${key} ${label})
  endforeach()
endforeach()
foreach(name IN LISTS labelled)
  string(SHA1 key "${name}")
  string(APPEND script "set_tests_properties([==[${TEST_PREFIX}${name}]==] PROPERTIES LABELS \"${labels_${key}}\")\n")
endforeach()
file(WRITE "${CTEST_FILE}" "${script}")
