# The `longstream` Python module (pybind11): the public C++ API (include/longstream/) with
# NumPy arrays in and out, plus longstream.frames(), the CLI's frame decoding (OpenCV; the
# C++ library itself links none). docs/api.md, "Python".
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs videoio)

pybind11_add_module(longstream_python MODULE
  src/module.cpp src/errors.cpp src/arguments.cpp src/device.cpp src/model.cpp src/session.cpp src/results.cpp src/frames.cpp
  # The CLI's folder/video reading and decoding, so frames() gives what `run --input` feeds.
  "${PROJECT_SOURCE_DIR}/cli/frame_source.cpp" "${PROJECT_SOURCE_DIR}/cli/image_decode.cpp")
# `import longstream` finds longstream.cpython-*.so in build/python/module/ (PYTHONPATH).
set(LONGSTREAM_PYTHON_MODULE_DIR "${CMAKE_CURRENT_BINARY_DIR}/module" CACHE INTERNAL "")
set_target_properties(longstream_python PROPERTIES
  OUTPUT_NAME longstream
  LIBRARY_OUTPUT_DIRECTORY "${LONGSTREAM_PYTHON_MODULE_DIR}")
target_include_directories(longstream_python PRIVATE "${PROJECT_SOURCE_DIR}" "${PROJECT_SOURCE_DIR}/include"
                           ${OpenCV_INCLUDE_DIRS})
target_link_libraries(longstream_python PRIVATE longstream_vk longstream_host ${OpenCV_LIBS} Threads::Threads
                      longstream_warnings)

# `cmake --install`: into the interpreter's site-packages (or LONGSTREAM_PYTHON_INSTALL_DIR;
# a relative one is under the install prefix), with an RPATH that finds the installed
# liblongstream_vk.so: relative to the module when both lie under the prefix (any --prefix
# works), else the configured prefix's library folder.
set(LONGSTREAM_PYTHON_INSTALL_DIR "${Python3_SITEARCH}" CACHE PATH
    "Where `cmake --install` puts the longstream Python module (default: the interpreter's site-packages)")
if(IS_ABSOLUTE "${LONGSTREAM_PYTHON_INSTALL_DIR}")
  set(longstream_python_rpath "${CMAKE_INSTALL_FULL_LIBDIR}")
else()
  file(RELATIVE_PATH longstream_python_to_lib "/p/${LONGSTREAM_PYTHON_INSTALL_DIR}" "/p/${CMAKE_INSTALL_LIBDIR}")
  set(longstream_python_rpath "$ORIGIN/${longstream_python_to_lib}")
endif()
set_target_properties(longstream_python PROPERTIES INSTALL_RPATH "${longstream_python_rpath}")
install(TARGETS longstream_python LIBRARY DESTINATION "${LONGSTREAM_PYTHON_INSTALL_DIR}" COMPONENT python)

if(LONGSTREAM_BUILD_TESTS AND LONGSTREAM_BUILD_CLI)
  # The pytest suite, against the golden weights and the CLI built beside it; -s so that
  # a validation-layer message reaches ctest's FAIL_REGULAR_EXPRESSION.
  add_test(NAME Python.Pytest
           COMMAND "${Python3_EXECUTABLE}" -m pytest -q -s -p no:cacheprovider "${CMAKE_CURRENT_SOURCE_DIR}/tests")
  set_tests_properties(Python.Pytest PROPERTIES
    ENVIRONMENT "LONGSTREAM_VALIDATION=1;PYTHONPATH=${LONGSTREAM_PYTHON_MODULE_DIR};PYTHONDONTWRITEBYTECODE=1;LONGSTREAM_GOLDEN_DIR=${LONGSTREAM_GOLDEN_DIR};LONGSTREAM_CLI=$<TARGET_FILE:longstream>;LONGSTREAM_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
    FAIL_REGULAR_EXPRESSION "\\[vulkan validation\\]"
    TIMEOUT 300)
endif()
