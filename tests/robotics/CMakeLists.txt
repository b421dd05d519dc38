# The robotics hand-off (docs/robotics.md): MCAP recordings and the Foxglove WebSocket feed,
# checked with independent readers from PyPI (make_readers_venv.sh; label robotics).
set(LONGSTREAM_ROBOTICS_VENV "${CMAKE_CURRENT_BINARY_DIR}/readers-venv")
add_test(NAME Robotics.ReadersVenv
         COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/make_readers_venv.sh" "${LONGSTREAM_ROBOTICS_VENV}")
set_tests_properties(Robotics.ReadersVenv PROPERTIES LABELS robotics TIMEOUT 600 FIXTURES_SETUP robotics_readers)
# Tests using the readers: COMMAND "${LONGSTREAM_ROBOTICS_VENV}/bin/python" ..., and
# set_tests_properties(... FIXTURES_REQUIRED robotics_readers LABELS robotics)
