# The robotics hand-off (docs/robotics.md): MCAP recordings and the Foxglove WebSocket feed,
# checked with independent readers from PyPI (make_readers_venv.sh; label robotics).
set(LONGSTREAM_ROBOTICS_VENV "${CMAKE_CURRENT_BINARY_DIR}/readers-venv")
add_test(NAME Robotics.ReadersVenv
         COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/make_readers_venv.sh" "${LONGSTREAM_ROBOTICS_VENV}")
set_tests_properties(Robotics.ReadersVenv PROPERTIES LABELS robotics TIMEOUT 600 FIXTURES_SETUP robotics_readers)
# Tests using the readers: COMMAND "${LONGSTREAM_ROBOTICS_VENV}/bin/python" ..., and
# set_tests_properties(... FIXTURES_REQUIRED robotics_readers LABELS robotics)

# run --mcap / export --mcap against mcap + mcap-ros2-support and rosbags (docs/robotics.md).
add_test(NAME Robotics.McapRecording
         COMMAND "${LONGSTREAM_ROBOTICS_VENV}/bin/python" -B "${CMAKE_CURRENT_SOURCE_DIR}/mcap_recording_test.py"
                 --build "${PROJECT_BINARY_DIR}" --work "${PROJECT_BINARY_DIR}/test_tmp/mcap_recording")
set_tests_properties(Robotics.McapRecording PROPERTIES FIXTURES_REQUIRED robotics_readers LABELS robotics TIMEOUT 600)

# The Foxglove feed (run --foxglove) with a WebSocket client from the venv, during live MJPEG
# runs of the tiny golden model (foxglove_feed_test.py says what each case checks).
foreach(case subscribe slow options)
  add_test(NAME Robotics.FoxgloveFeed.${case}
           COMMAND "${LONGSTREAM_ROBOTICS_VENV}/bin/python" -B "${CMAKE_CURRENT_SOURCE_DIR}/foxglove_feed_test.py"
                   --case ${case} --longstream $<TARGET_FILE:longstream>
                   --model "${LONGSTREAM_GOLDEN_DIR}/tiny_weights.safetensors"
                   --work "${CMAKE_CURRENT_BINARY_DIR}/foxglove")
  set_tests_properties(Robotics.FoxgloveFeed.${case} PROPERTIES FIXTURES_REQUIRED robotics_readers LABELS robotics
                       TIMEOUT 600 ENVIRONMENT "LONGSTREAM_VALIDATION=1")
endforeach()
# The slow-client case compares two runs' latencies: alone, so other tests do not skew them.
set_tests_properties(Robotics.FoxgloveFeed.slow PROPERTIES RUN_SERIAL TRUE)
