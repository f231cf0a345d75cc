# cmake -DDRIVER=exe -DLEVEL=file "-DEXPECT=text" -P expect_fail.cmake: `DRIVER validate LEVEL` must
# exit 1 (not crash) and print EXPECT (a plain substring) on stderr.
execute_process(COMMAND ${DRIVER} validate ${LEVEL} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
message("${out}${err}")
if(NOT rc EQUAL 1)
  message(FATAL_ERROR "expected exit status 1, got ${rc}")
endif()
string(FIND "${err}" "${EXPECT}" pos)
if(pos EQUAL -1)
  message(FATAL_ERROR "stderr does not contain: ${EXPECT}")
endif()
