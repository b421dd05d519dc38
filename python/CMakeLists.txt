# The `longstream` Python module (pybind11): the public C++ API (include/longstream/) with
# NumPy arrays in and out, plus longstream.frames(), the io layer's frame sources (OpenCV;
# the C++ library itself links none). docs/api.md, "Python".

set(binding_sources src/module.cpp src/errors.cpp src/arguments.cpp src/device.cpp src/model.cpp src/session.cpp
    src/results.cpp src/frames.cpp)
# NO_EXTRAS: no LTO (it would only lengthen the build; the engine is a separate library).
pybind11_add_module(longstream_python MODULE NO_EXTRAS ${binding_sources})
# The bindings only convert arguments: -Os compiles them a quarter faster than -O3 (as
# pybind11's OPT_SIZE).
set_source_files_properties(${binding_sources} PROPERTIES COMPILE_OPTIONS -Os)
# `import longstream` finds longstream.cpython-*.so in build/python/module/ (PYTHONPATH).
set(LONGSTREAM_PYTHON_MODULE_DIR "${CMAKE_CURRENT_BINARY_DIR}/module" CACHE INTERNAL "")
set_target_properties(longstream_python PROPERTIES
  OUTPUT_NAME longstream
  LIBRARY_OUTPUT_DIRECTORY "${LONGSTREAM_PYTHON_MODULE_DIR}")
target_include_directories(longstream_python PRIVATE "${PROJECT_SOURCE_DIR}" "${PROJECT_SOURCE_DIR}/include")
target_link_libraries(longstream_python PRIVATE longstream_vk longstream_io Threads::Threads longstream_warnings)

# `cmake --install`: into the interpreter's site-packages folder under the install prefix
# (site_packages_dir.py; Debian, prefix /usr/local: lib/python3.11/dist-packages), or
# LONGSTREAM_PYTHON_INSTALL_DIR (relative: under the prefix). A relative folder gets an
# $ORIGIN-relative RPATH to the prefix's library folder, so any --prefix works; an absolute
# one the configured prefix's library folder.
execute_process(COMMAND "${Python3_EXECUTABLE}" "${CMAKE_CURRENT_SOURCE_DIR}/site_packages_dir.py" "${CMAKE_INSTALL_PREFIX}"
                OUTPUT_VARIABLE longstream_site OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE longstream_site_failed)
if(longstream_site_failed)
  message(FATAL_ERROR "LONGSTREAM_PYTHON: ${Python3_EXECUTABLE} python/site_packages_dir.py failed")
endif()
set(LONGSTREAM_PYTHON_INSTALL_DIR "${longstream_site}" CACHE PATH
    "Where `cmake --install` puts the longstream Python module (relative: under the install prefix)")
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
  # a validation-layer message reaches ctest's FAIL_REGULAR_EXPRESSION; temporary files in
  # the build tree (emptied by each run), nothing written into the sources.
  add_test(NAME Python.Pytest
           COMMAND "${Python3_EXECUTABLE}" -m pytest -q -s -p no:cacheprovider
                   "--basetemp=${CMAKE_CURRENT_BINARY_DIR}/pytest-tmp" "${CMAKE_CURRENT_SOURCE_DIR}/tests")
  set_tests_properties(Python.Pytest PROPERTIES
    ENVIRONMENT "LONGSTREAM_VALIDATION=1;PYTHONPATH=${LONGSTREAM_PYTHON_MODULE_DIR};PYTHONDONTWRITEBYTECODE=1;LONGSTREAM_GOLDEN_DIR=${LONGSTREAM_GOLDEN_DIR};LONGSTREAM_CLI=$<TARGET_FILE:longstream>;LONGSTREAM_SOURCE_DIR=${PROJECT_SOURCE_DIR};LONGSTREAM_BUILD_DIR=${PROJECT_BINARY_DIR};CMAKE_COMMAND=${CMAKE_COMMAND};LONGSTREAM_PYTHON_INSTALL_DIR=${LONGSTREAM_PYTHON_INSTALL_DIR}"
    FAIL_REGULAR_EXPRESSION "\\[vulkan validation\\]"
    TIMEOUT 900 COST 800)  # long: started early beside the short suites
endif()
