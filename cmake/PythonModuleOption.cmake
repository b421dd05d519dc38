# LONGSTREAM_PYTHON: build the `longstream` Python module (python/). On by default where
# pybind11, Python 3's development files and NumPy are found (and pytest, for the tests),
# in a build that links OpenCV (frames() decodes with it), without sanitizers and with the
# shared libstdc++ (an extension module must share the interpreter's) and the shared library
# it binds (LONGSTREAM_BUILD_LIBRARY). Otherwise off, saying why.
set(longstream_python_default OFF)
set(longstream_python_why "")
if(NOT LONGSTREAM_WITH_OPENCV)
  set(longstream_python_why "LONGSTREAM_WITH_OPENCV is OFF")
elseif(LONGSTREAM_SANITIZE)
  set(longstream_python_why "LONGSTREAM_SANITIZE is ON")
elseif(LONGSTREAM_STATIC_LIBSTDCXX)
  set(longstream_python_why "LONGSTREAM_STATIC_LIBSTDCXX is ON")
elseif(NOT TARGET longstream_vk)
  set(longstream_python_why "LONGSTREAM_BUILD_LIBRARY is OFF (the module binds the shared library)")
else()
  find_package(Python3 QUIET COMPONENTS Interpreter Development.Module NumPy)
  if(NOT Python3_FOUND)
    set(longstream_python_why
        "no Python 3 with development files and NumPy (Debian: python3-dev python3-numpy; or -DPython3_EXECUTABLE=...)")
  else()
    # Only with Python3 found: pybind11 then uses it (its own search fails hard, QUIET or not).
    find_package(pybind11 2.6 CONFIG QUIET)
    if(LONGSTREAM_BUILD_TESTS)
      execute_process(COMMAND "${Python3_EXECUTABLE}" -c "import pytest" RESULT_VARIABLE longstream_no_pytest
                      OUTPUT_QUIET ERROR_QUIET)
    endif()
    if(NOT pybind11_FOUND)
      set(longstream_python_why "no pybind11 (Debian: pybind11-dev)")
    elseif(longstream_no_pytest)
      set(longstream_python_why "no pytest in ${Python3_EXECUTABLE} for the module's tests (Debian: python3-pytest)")
    else()
      set(longstream_python_default ON)
    endif()
  endif()
endif()
option(LONGSTREAM_PYTHON "Build the longstream Python module (pybind11)" ${longstream_python_default})

if(LONGSTREAM_PYTHON)
  if(NOT TARGET longstream_vk)
    message(FATAL_ERROR "LONGSTREAM_PYTHON needs the shared library (LONGSTREAM_BUILD_LIBRARY=ON)")
  endif()
  find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module NumPy)
  find_package(pybind11 2.6 CONFIG REQUIRED)
  if(LONGSTREAM_BUILD_TESTS)
    execute_process(COMMAND "${Python3_EXECUTABLE}" -c "import pytest" RESULT_VARIABLE longstream_no_pytest
                    OUTPUT_QUIET ERROR_QUIET)
    if(longstream_no_pytest)
      message(FATAL_ERROR "LONGSTREAM_PYTHON: ${Python3_EXECUTABLE} has no pytest for the module's tests "
                          "(Debian: python3-pytest), or configure with -DLONGSTREAM_PYTHON=OFF")
    endif()
  endif()
  message(STATUS "Python module: ON (${Python3_EXECUTABLE}, Python ${Python3_VERSION}; -DLONGSTREAM_PYTHON=OFF to skip)")
elseif(longstream_python_why)
  message(STATUS "Python module: OFF (${longstream_python_why})")
else()
  message(STATUS "Python module: OFF (-DLONGSTREAM_PYTHON=OFF)")
endif()
