# LONGSTREAM_PYTHON: build the `longstream` Python module (python/). ON, OFF or AUTO (the
# default, decided again at every configure so that installing what it needs turns it on): on where
# pybind11, Python 3's development files and NumPy are found (and pytest, for the tests),
# in a build that links OpenCV (frames() decodes with it), without sanitizers and with the
# shared libstdc++ (an extension module must share the interpreter's) and the shared library
# it binds (LONGSTREAM_BUILD_LIBRARY). Otherwise off, saying why; under CI=true a module
# that is off for want of Python, NumPy, pybind11 or pytest is a configure error, so CI can
# never pass without the module's tests (builds that turn it off by their options may).
set(longstream_python_default OFF)
set(longstream_python_why "")
set(longstream_python_missing OFF)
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
    set(longstream_python_missing ON)
  else()
    # Only with Python3 found: pybind11 then uses it (its own search fails hard, QUIET or not).
    find_package(pybind11 2.6 CONFIG QUIET)
    if(LONGSTREAM_BUILD_TESTS)
      execute_process(COMMAND "${Python3_EXECUTABLE}" -c "import pytest" RESULT_VARIABLE longstream_no_pytest
                      OUTPUT_QUIET ERROR_QUIET)
    endif()
    if(NOT pybind11_FOUND)
      set(longstream_python_why "no pybind11 (Debian: pybind11-dev)")
      set(longstream_python_missing ON)
    elseif(longstream_no_pytest)
      set(longstream_python_why "no pytest in ${Python3_EXECUTABLE} for the module's tests (Debian: python3-pytest)")
      set(longstream_python_missing ON)
    else()
      set(longstream_python_default ON)
    endif()
  endif()
endif()
set(LONGSTREAM_PYTHON AUTO CACHE STRING "Build the longstream Python module (pybind11): ON, OFF or AUTO")
set(longstream_python_auto OFF)
if(LONGSTREAM_PYTHON STREQUAL "AUTO")
  set(longstream_python_auto ON)
  set(LONGSTREAM_PYTHON ${longstream_python_default})
endif()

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
elseif(longstream_python_auto AND longstream_python_missing AND "$ENV{CI}" STREQUAL "true")
  message(FATAL_ERROR "CI=true: the Python module would be off: ${longstream_python_why}")
elseif(longstream_python_why)
  message(STATUS "Python module: OFF (${longstream_python_why})")
else()
  message(STATUS "Python module: OFF (-DLONGSTREAM_PYTHON=OFF)")
endif()
