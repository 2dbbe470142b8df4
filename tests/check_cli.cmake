# Runs the grainscale CLI and checks its exit code and output.
#   -DCLI=path -DARGS="scale;file.json" -DEXPECT_RC=2 [-DEXPECT_FILE=fragment.txt | -DEXPECT="text"]
# The fragment must occur in stdout or stderr. Used for the bad scenes and the examples.
separate_arguments(args NATIVE_COMMAND "${ARGS}")
execute_process(COMMAND "${CLI}" ${args} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(DEFINED EXPECT_FILE)
  file(READ "${EXPECT_FILE}" EXPECT)
  string(STRIP "${EXPECT}" EXPECT)
endif()
if(NOT "${rc}" STREQUAL "${EXPECT_RC}")
  message(FATAL_ERROR "exit code ${rc}, expected ${EXPECT_RC}\nstdout:\n${out}\nstderr:\n${err}")
endif()
if(DEFINED EXPECT AND NOT EXPECT STREQUAL "")
  string(FIND "${out}${err}" "${EXPECT}" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "output lacks \"${EXPECT}\"\nstdout:\n${out}\nstderr:\n${err}")
  endif()
endif()
