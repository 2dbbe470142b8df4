# Runs the grainscale CLI and checks its exit code and output. Used for the bad-input corpus
# (tests/bad_inputs/) and the examples.
#   -DCLI=path
#   -DARGS="scale;file.json" | -DARGS_FILE=case.args   (the arguments, shell-quoted; @DIR@ is the
#                                                        scratch directory, @INPUTS@ tests/bad_inputs)
#   -DEXPECT_RC=2 [-DEXPECT_FILE=case.expect | -DEXPECT="text"]
#   [-DSCRATCH=dir]          fresh directory for the run (removed first); the user database of
#                            the run is kept in it (XDG_DATA_HOME=SCRATCH/xdg, GRAINSCALE_DB unset)
#   [-DBEFORE_ARGS="..."]    a command that must succeed first (e.g. seed a user database)
#   [-DAFTER_ARGS="..." -DAFTER_EXPECT="text"]  a command run afterwards whose output must contain
#                            the text (e.g. the user database still holds exactly the seed row)
# An expect file holds one fragment per non-empty line; each must occur in stdout or stderr. A
# first line "exit N" sets the expected exit code instead of EXPECT_RC.
# The project's policies (CMP0053 NEW above all: under the old rules "@INPUTS@" in a quoted
# argument is itself expanded as a variable reference, so the placeholder was never replaced).
cmake_minimum_required(VERSION 3.25)

function(grainscale_fill_placeholders var text)
  string(REPLACE "@DIR@" "${SCRATCH}" text "${text}")
  string(REPLACE "@INPUTS@" "${INPUTS}" text "${text}")
  set(${var} "${text}" PARENT_SCOPE)
endfunction()

# Sets out_rc, out_output (stdout and stderr, what the fragments are searched in) and out_report
# (the command line and both streams, for failure messages).
function(grainscale_run_cli command_line out_rc out_output out_report)
  grainscale_fill_placeholders(command_line "${command_line}")
  separate_arguments(args UNIX_COMMAND "${command_line}")
  execute_process(COMMAND "${CLI}" ${args} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  set(${out_rc} "${rc}" PARENT_SCOPE)
  set(${out_output} "${out}\n${err}" PARENT_SCOPE)
  set(${out_report} "command: grainscale ${command_line}\nstdout:\n${out}\nstderr:\n${err}" PARENT_SCOPE)
endfunction()

if(DEFINED SCRATCH)
  file(REMOVE_RECURSE "${SCRATCH}")
  file(MAKE_DIRECTORY "${SCRATCH}")
  set(ENV{XDG_DATA_HOME} "${SCRATCH}/xdg")
  unset(ENV{GRAINSCALE_DB})
endif()

set(fragments "")
if(DEFINED EXPECT_FILE)
  file(STRINGS "${EXPECT_FILE}" lines)
  foreach(line IN LISTS lines)
    string(STRIP "${line}" line)
    if(line MATCHES "^exit ([0-9]+)$")
      set(EXPECT_RC "${CMAKE_MATCH_1}")
    elseif(NOT line STREQUAL "")
      grainscale_fill_placeholders(line "${line}")
      list(APPEND fragments "${line}")
    endif()
  endforeach()
elseif(DEFINED EXPECT AND NOT EXPECT STREQUAL "")
  list(APPEND fragments "${EXPECT}")
endif()
if(DEFINED ARGS_FILE)
  file(READ "${ARGS_FILE}" ARGS)
  string(STRIP "${ARGS}" ARGS)
endif()

if(DEFINED BEFORE_ARGS)
  grainscale_run_cli("${BEFORE_ARGS}" rc output report)
  if(NOT rc STREQUAL "0")
    message(FATAL_ERROR "set-up command failed (exit code ${rc})\n${report}")
  endif()
endif()

grainscale_run_cli("${ARGS}" rc output text)
if(NOT "${rc}" STREQUAL "${EXPECT_RC}")
  message(FATAL_ERROR "exit code ${rc}, expected ${EXPECT_RC}\n${text}")
endif()
foreach(fragment IN LISTS fragments)
  string(FIND "${output}" "${fragment}" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "output lacks \"${fragment}\"\n${text}")
  endif()
endforeach()

if(DEFINED AFTER_ARGS)
  grainscale_run_cli("${AFTER_ARGS}" rc after_output after_text)
  string(FIND "${after_output}" "${AFTER_EXPECT}" at)
  if(NOT rc STREQUAL "0" OR at EQUAL -1)
    message(FATAL_ERROR "after the bad input, the check command (exit code ${rc}) lacks \"${AFTER_EXPECT}\"\n"
                        "${after_text}\n--- the bad-input run was:\n${text}")
  endif()
endif()
