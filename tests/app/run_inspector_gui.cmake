# Starts geomatch-inspector under Xvfb on a bundled hand and object, runs a few frames, takes a
# screenshot of the whole window, then checks that the picture is a real UI (not blank).
file(REMOVE "${OUT}")
execute_process(
  COMMAND ${XVFB_RUN} -a -s "-screen 0 1400x900x24" ${INSPECTOR} --hand gripper3 --object torus
          --size 1280x800 --run-frames 8 --screenshot ${OUT}
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err TIMEOUT 120)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "inspector exited with ${rc}: ${out} ${err}")
endif()
execute_process(COMMAND ${CHECK} ${OUT} 1280 800 RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "screenshot check failed: ${out} ${err}")
endif()
message(STATUS "${out}")
