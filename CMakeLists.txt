cmake_minimum_required(VERSION 3.25)
project(longstream_vk VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# The tests need GoogleTest (and the tools of .ci/packages-test.txt). AUTO (the default):
# built where GoogleTest is found, decided again at every configure, so a build folder made
# on a machine set up only to build and run (.ci/packages-build.txt) gains its tests once
# the test packages are installed. Under CI=true, tests left out for want of GoogleTest are
# a configure error.
set(LONGSTREAM_BUILD_TESTS AUTO CACHE STRING "Build the test suites: ON, OFF or AUTO (where GoogleTest is found)")
if(LONGSTREAM_BUILD_TESTS STREQUAL "AUTO")
  find_package(GTest QUIET)
  if(GTest_FOUND)
    set(LONGSTREAM_BUILD_TESTS ON)
  elseif("$ENV{CI}" STREQUAL "true")
    message(FATAL_ERROR "CI=true: no GoogleTest, so no tests (apt-get install $(cat .ci/packages-test.txt))")
  else()
    set(LONGSTREAM_BUILD_TESTS OFF)
    message(STATUS "Tests: OFF (no GoogleTest; apt-get install $(cat .ci/packages-test.txt) for them)")
  endif()
endif()
option(LONGSTREAM_BUILD_CLI "Build the longstream CLI" ON)
# OFF: nothing links OpenCV. `longstream` then has the commands that need no images
# (devices, verify, convert; run, eval and example say that this build lacks them),
# longstream-bench has no --plot, and cli_tests are not built. benchmarks/device/bundle.sh
# packs such a build for bare GPU hosts (docs/performance.md, "Device check").
option(LONGSTREAM_WITH_OPENCV "Build the image commands (run, eval, example), the bench's --plot and cli_tests with OpenCV" ON)
option(LONGSTREAM_BUILD_BENCHMARKS "Build the benchmark harness" ON)
# The device bundle's hosts may have another libstdc++ than the build machine (Debian 12's
# needs glibc 2.36); linked in (with cmake/glibc_compat.cpp), the executables need only
# glibc >= 2.34 and the host's libgcc_s. On by default in an OpenCV-free build, the one
# benchmarks/device/bundle.sh packs.
if(LONGSTREAM_WITH_OPENCV)
  set(longstream_static_cxx_default OFF)
else()
  set(longstream_static_cxx_default ON)
endif()
option(LONGSTREAM_STATIC_LIBSTDCXX "Link libstdc++ and libgcc statically into the executables"
       ${longstream_static_cxx_default})
option(LONGSTREAM_FUZZ "Build libFuzzer targets (needs clang)" OFF)
option(LONGSTREAM_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
set(LONGSTREAM_GOLDEN_DIR "${CMAKE_SOURCE_DIR}/../shared/golden" CACHE PATH
    "Golden reference tensors (never copied into the project)")

if(LONGSTREAM_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

if(LONGSTREAM_STATIC_LIBSTDCXX)
  # Compiled at configure time so that every link line can name it (an object file is
  # always linked, wherever it stands on the line).
  set(longstream_glibc_compat "${CMAKE_BINARY_DIR}/glibc_compat.o")
  execute_process(COMMAND "${CMAKE_CXX_COMPILER}" -O2 -fPIC -c "${CMAKE_SOURCE_DIR}/cmake/glibc_compat.cpp"
                          -o "${longstream_glibc_compat}"
                  RESULT_VARIABLE longstream_glibc_compat_result)
  if(NOT longstream_glibc_compat_result EQUAL 0)
    message(FATAL_ERROR "cannot compile cmake/glibc_compat.cpp for LONGSTREAM_STATIC_LIBSTDCXX")
  endif()
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${CMAKE_SOURCE_DIR}/cmake/glibc_compat.cpp")
  # --gc-sections drops the unused parts of the static libstdc++ (about a fifth of each executable).
  add_link_options(-static-libstdc++ -Wl,--gc-sections "${longstream_glibc_compat}")
endif()

# Warnings as errors on project code only (applied per target).
add_library(longstream_warnings INTERFACE)
# Vulkan structs are initialised as {sType, pNext} with the rest zeroed, on purpose.
target_compile_options(longstream_warnings INTERFACE -Wall -Wextra -Werror -Wno-missing-field-initializers)

find_package(Vulkan REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(glm REQUIRED)
find_package(Threads REQUIRED)

include(GNUInstallDirs)
include(cmake/PythonInterpreter.cmake)
include(cmake/EmbedShaders.cmake)
include(cmake/OpenCVModules.cmake)

add_subdirectory(numeric)
add_subdirectory(shaders)
add_subdirectory(runtime)
add_subdirectory(graph)
add_subdirectory(engine)
# The engine libraries are linked into the shared library of the public API
# (engine/api/), which exports only what include/longstream/ declares: position-independent
# code and hidden symbols, in every build so that all builds compile them alike.
foreach(lib longstream_shaders longstream_runtime longstream_graph longstream_host longstream_engine)
  set_target_properties(${lib} PROPERTIES POSITION_INDEPENDENT_CODE ON CXX_VISIBILITY_PRESET hidden
                        VISIBILITY_INLINES_HIDDEN ON)
endforeach()
# The shared library longstream_vk (public API, include/longstream/). Not with the static
# libstdc++ of the device bundle's executables: a library shares the application's.
if(LONGSTREAM_STATIC_LIBSTDCXX)
  set(longstream_library_default OFF)
else()
  set(longstream_library_default ON)
endif()
option(LONGSTREAM_BUILD_LIBRARY "Build and install the shared library of the public C++ API"
       ${longstream_library_default})
if(LONGSTREAM_BUILD_LIBRARY AND LONGSTREAM_STATIC_LIBSTDCXX)
  message(FATAL_ERROR "LONGSTREAM_BUILD_LIBRARY needs LONGSTREAM_STATIC_LIBSTDCXX=OFF")
endif()
if(LONGSTREAM_BUILD_LIBRARY)
  add_subdirectory(engine/api)
endif()

# Between the engine and the front ends: options, file formats, frame sources, writers.
add_subdirectory(io)

if(LONGSTREAM_BUILD_CLI)
  add_subdirectory(cli)
endif()
if(LONGSTREAM_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
if(LONGSTREAM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
include(cmake/Install.cmake)
include(cmake/PythonModuleOption.cmake)
if(LONGSTREAM_PYTHON)
  add_subdirectory(python)
endif()
include(cmake/Packaging.cmake)
