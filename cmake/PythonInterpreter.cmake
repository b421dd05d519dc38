# Which Python 3 the build uses (the module, its pytest suite and the test scripts), chosen
# before anything calls find_package(Python3): the first python3 on PATH when it has what the
# module needs (NumPy, its development headers), else /usr/bin/python3 when that has it (a
# pyenv or virtualenv python3 first on PATH often lacks Debian's python3-numpy). Says which
# one, and why. -DPython3_EXECUTABLE=... decides instead.
#
# longstream_python_lacks(<python> <out>): what <python> lacks for the module ("" if nothing).
function(longstream_python_lacks python out)
  execute_process(
    COMMAND "${python}" -c
      "import os, sysconfig\ntry:\n import numpy\nexcept ImportError:\n print('NumPy'); raise SystemExit\nif not os.path.exists(os.path.join(sysconfig.get_paths()['include'], 'Python.h')): print('development headers')"
    OUTPUT_VARIABLE lacks OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE rc ERROR_QUIET)
  if(NOT rc EQUAL 0)
    set(lacks "a working interpreter")
  endif()
  set(${out} "${lacks}" PARENT_SCOPE)
endfunction()

if(NOT Python3_EXECUTABLE)
  find_program(longstream_first_python3 NAMES python3 NO_CACHE)
  set(longstream_python_candidates "")
  if(longstream_first_python3)
    list(APPEND longstream_python_candidates "${longstream_first_python3}")
  endif()
  if(EXISTS /usr/bin/python3 AND NOT longstream_first_python3 STREQUAL "/usr/bin/python3")
    list(APPEND longstream_python_candidates /usr/bin/python3)
  endif()
  set(longstream_python_passed_over "")
  foreach(candidate IN LISTS longstream_python_candidates)
    longstream_python_lacks("${candidate}" lacks)
    if(lacks STREQUAL "")
      set(Python3_EXECUTABLE "${candidate}" CACHE FILEPATH "The Python 3 interpreter of the module and the tests")
      break()
    endif()
    if(longstream_python_passed_over)
      string(APPEND longstream_python_passed_over ", ")
    endif()
    string(APPEND longstream_python_passed_over "${candidate} lacks ${lacks}")
  endforeach()
  if(Python3_EXECUTABLE)
    if(longstream_python_passed_over)
      message(STATUS "Python: ${Python3_EXECUTABLE} (${longstream_python_passed_over})")
    else()
      message(STATUS "Python: ${Python3_EXECUTABLE}")
    endif()
  elseif(longstream_python_passed_over)
    # None has NumPy: the test scripts still run on the first one; the module stays off.
    message(STATUS "Python: no python3 with NumPy and development headers (${longstream_python_passed_over})")
  endif()
endif()
