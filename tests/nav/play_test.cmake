# Runs `foldspace play` (through nav_play_driver) on a scripted walk and checks where it ends.
# MODE=headless: replay without a window, render two screenshots with the GPU tracer.
# MODE=window:   the same replay in a GLFW window with a Vulkan swapchain under Xvfb, 20 frames.
file(MAKE_DIRECTORY ${OUT})
set(level ${CONTENT}/levels/house3_4d.json)
set(script ${SRC}/scripts/house_walk.txt)
if(MODE STREQUAL "headless")
  execute_process(COMMAND ${DRIVER} ${level} --headless --replay ${script} --shots ${OUT}/headless
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  message("${out}${err}")
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "play --headless failed: ${rc}")
  endif()
  if(NOT out MATCHES "final: tick 153 room gray pos 3\\.5499")
    message(FATAL_ERROR "unexpected final state")
  endif()
  if(NOT err MATCHES "no GPU tracer" AND NOT EXISTS ${OUT}/headless_00133.png)
    message(FATAL_ERROR "screenshot missing")
  endif()
  # record while replaying: the recorded script replays to the same state
  execute_process(COMMAND ${DRIVER} ${level} --headless --replay ${script} --record ${OUT}/again.txt --quiet
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out2)
  execute_process(COMMAND ${DRIVER} ${level} --headless --replay ${OUT}/again.txt --quiet RESULT_VARIABLE rc3 OUTPUT_VARIABLE out3)
  string(REGEX MATCH "final:[^\n]*" f2 "${out2}")
  string(REGEX MATCH "final:[^\n]*" f3 "${out3}")
  if(NOT rc EQUAL 0 OR NOT rc3 EQUAL 0 OR NOT f2 STREQUAL f3)
    message(FATAL_ERROR "record/replay mismatch: '${f2}' vs '${f3}'")
  endif()
  # the free camera of Sec. 3.2: moves through the door into gray too
  execute_process(COMMAND ${DRIVER} ${level} --headless --fly --replay ${script} --quiet RESULT_VARIABLE rc4 OUTPUT_VARIABLE out4)
  if(NOT rc4 EQUAL 0 OR NOT out4 MATCHES "final: tick 153 room gray [^\n]* crossings 1 \\(fly\\)")
    message(FATAL_ERROR "fly replay: ${rc4} ${out4}")
  endif()
  # the screenshot comes from the presenter at output size
  if(NOT err MATCHES "no GPU tracer" AND NOT out MATCHES "screenshot [^\n]*headless_00133.png \\(640x360\\)")
    message(FATAL_ERROR "screenshot not at the output size")
  endif()
  # play --bench offscreen: the timing summary
  execute_process(COMMAND ${DRIVER} ${level} --headless --bench 8 --size 160x90 RESULT_VARIABLE rc5 OUTPUT_VARIABLE out5 ERROR_VARIABLE err5)
  message("${out5}${err5}")
  if(NOT rc5 EQUAL 0 OR NOT out5 MATCHES "bench: [0-9]+ frames in [^\n]* fps; frame time p50 [^\n]* p95 [^\n]* p99"
     OR NOT out5 MATCHES "bench: per frame: trace [^\n]* present [^\n]* simulation")
    message(FATAL_ERROR "play --bench: ${rc5}")
  endif()
else()
  execute_process(COMMAND ${XVFB_RUN} -a -s "-screen 0 1280x720x24" ${DRIVER} ${level} --replay ${script} --max-frames 20
                          --size 640x360 --shots ${OUT}/window
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err TIMEOUT 120)
  message("${out}${err}")
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "play in a window failed: ${rc}")
  endif()
  if(NOT out MATCHES "window: [0-9]+ frames")
    message(FATAL_ERROR "no frames presented")
  endif()
  if(NOT out MATCHES "frames: [0-9]+ frames in [^\n]* p95")
    message(FATAL_ERROR "no frame-time summary at exit")
  endif()
endif()
