# Runs `foldspace play --headless` (through nav_play_driver) on LEVEL with the input script SCRIPT and
# checks that the player ends in room ROOM, and (GUIDE_ROOM, GUIDE_TICKS) that the level's first guide
# is in GUIDE_ROOM after GUIDE_TICKS idle ticks, having crossed GUIDE_CROSSINGS doors.
execute_process(COMMAND ${DRIVER} ${LEVEL} --headless --replay ${SCRIPT} --quiet
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
message("${out}${err}")
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "play --headless failed: ${rc}")
endif()
if(NOT out MATCHES "final: tick [0-9]+ room ${ROOM} ")
  message(FATAL_ERROR "expected to end in room ${ROOM}")
endif()
if(GUIDE_ROOM)
  file(WRITE ${OUT}/idle_${GUIDE_TICKS}.txt "foldspace-input/1 60\n0 0 0 0 0 0 x${GUIDE_TICKS}\n")
  execute_process(COMMAND ${DRIVER} ${LEVEL} --headless --replay ${OUT}/idle_${GUIDE_TICKS}.txt --quiet
                  RESULT_VARIABLE rc2 OUTPUT_VARIABLE out2)
  message("${out2}")
  if(NOT rc2 EQUAL 0 OR NOT out2 MATCHES "guide [^\n]*: room ${GUIDE_ROOM} [^\n]* crossings ${GUIDE_CROSSINGS}")
    message(FATAL_ERROR "expected the guide in room ${GUIDE_ROOM} after ${GUIDE_TICKS} ticks")
  endif()
endif()
