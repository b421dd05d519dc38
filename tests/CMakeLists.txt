find_package(GTest REQUIRED)
include(GoogleTest)

# Shared test support: tensor comparison (no engine dependency) and golden files.
add_library(longstream_test_compare INTERFACE)
target_include_directories(longstream_test_compare INTERFACE "${PROJECT_SOURCE_DIR}")
target_link_libraries(longstream_test_compare INTERFACE GTest::gtest longstream_host)
target_compile_definitions(longstream_test_compare INTERFACE
  LONGSTREAM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  LONGSTREAM_BINARY_DIR="${PROJECT_BINARY_DIR}")
add_library(longstream_test_support STATIC support/golden.cpp)
target_link_libraries(longstream_test_support PUBLIC longstream_test_compare longstream_host PRIVATE longstream_warnings)
target_compile_definitions(longstream_test_support PUBLIC LONGSTREAM_GOLDEN_DIR_DEFAULT="${LONGSTREAM_GOLDEN_DIR}")

# Plain C++ reference implementations of every kernel, used only by tests.
file(GLOB reference_sources CONFIGURE_DEPENDS reference/*.cpp)
if(reference_sources)
  add_library(longstream_op_reference STATIC ${reference_sources})
  target_include_directories(longstream_op_reference PUBLIC "${PROJECT_SOURCE_DIR}")
  target_link_libraries(longstream_op_reference PRIVATE longstream_warnings)
else()
  add_library(longstream_op_reference INTERFACE)
endif()

# One executable per folder; a folder with no tests yet adds nothing.
# Files matching LONGSTREAM_TEST_EXCLUDE (a regex, when set) are left out.
function(longstream_test_suite name folder)
  file(GLOB_RECURSE sources CONFIGURE_DEPENDS "${folder}/*.cpp")
  if(LONGSTREAM_TEST_EXCLUDE)
    list(FILTER sources EXCLUDE REGEX "${LONGSTREAM_TEST_EXCLUDE}")
  endif()
  if(NOT sources)
    return()
  endif()
  add_executable(${name} ${sources})
  target_link_libraries(${name} PRIVATE longstream_test_compare GTest::gtest_main
                        longstream_warnings ${ARGN})
  # NO_PRETTY_VALUES: the cases are named by their name generators, not byte dumps.
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60 NO_PRETTY_VALUES
                       PROPERTIES ENVIRONMENT "LONGSTREAM_VALIDATION=1")
endfunction()

longstream_test_suite(host_tests host longstream_test_support longstream_op_reference longstream_float16)
# The fuzzers' entry functions, replayed on tests/fuzz/seeds and tests/fuzz/regressions
# (tests/host/fuzz_regression_test.cpp) in the ordinary build.
# (The eval readers' point-cloud half is io/formats, plain C++; the checkpoint container in
# engine/stream needs only the standard library and longstream_host.)
target_sources(host_tests PRIVATE fuzz/safetensors_header_fuzzer.cpp fuzz/torch_pickle_fuzzer.cpp
               fuzz/torch_checkpoint_fuzzer.cpp fuzz/model_config_fuzzer.cpp fuzz/eval_inputs_fuzzer.cpp
               fuzz/calibration_file_fuzzer.cpp fuzz/checkpoint_file_fuzzer.cpp
               ${PROJECT_SOURCE_DIR}/engine/stream/checkpoint_file.cpp)
target_link_libraries(host_tests PRIVATE longstream_formats)
longstream_test_suite(runtime_tests runtime longstream_runtime)
longstream_test_suite(op_tests ops longstream_graph longstream_op_reference longstream_float16)
longstream_test_suite(model_tests model longstream_test_support longstream_engine longstream_op_reference)
# The public C++ API (engine/api/), its objects linked with the static engine so that the
# tests compare with the engine's own sessions and count validation messages in one process.
if(TARGET longstream_api_objects)
  longstream_test_suite(api_tests api longstream_test_support longstream_api_objects longstream_engine)
endif()
if(LONGSTREAM_BUILD_CLI AND LONGSTREAM_WITH_OPENCV)  # the CLI tests read and write images
  # Without the benchmark harness (e.g. the fuzz preset) its end-to-end test has nothing to run.
  set(LONGSTREAM_TEST_EXCLUDE "")
  if(NOT TARGET longstream-bench)
    set(LONGSTREAM_TEST_EXCLUDE "/bench_command_test\\.cpp$")
  endif()
  longstream_test_suite(cli_tests cli longstream_test_support longstream_cli_objects)
  # The soak test: long, so only on request (-DLONGSTREAM_SLOW_TESTS=ON; ctest -L slow).
  option(LONGSTREAM_SLOW_TESTS "Build the slow soak test (label slow)" OFF)
  if(LONGSTREAM_SLOW_TESTS)
    add_executable(soak_tests soak/live_soak_test.cpp)
    target_link_libraries(soak_tests PRIVATE longstream_test_support longstream_test_compare longstream_io GTest::gtest_main
                          longstream_warnings)
    add_dependencies(soak_tests longstream)
    gtest_discover_tests(soak_tests DISCOVERY_MODE PRE_TEST PROPERTIES LABELS slow TIMEOUT 3600
                         ENVIRONMENT "LONGSTREAM_VALIDATION=1")
  endif()
  unset(LONGSTREAM_TEST_EXCLUDE)
  if(TARGET cli_tests)
    add_dependencies(cli_tests longstream)
    if(TARGET longstream-bench)
      add_dependencies(cli_tests longstream-bench)
    endif()
  endif()
endif()

# The device bundle for bare GPU hosts (benchmarks/device/bundle.sh) exists only in an
# OpenCV-free build: `cmake --build B --target device-bundle` builds what it packs, and the
# test packs it, checks it and runs the quick device check on lavapipe from it.
if(NOT LONGSTREAM_WITH_OPENCV AND LONGSTREAM_BUILD_CLI AND LONGSTREAM_BUILD_BENCHMARKS AND TARGET runtime_tests
   AND TARGET op_tests AND TARGET model_tests)
  add_custom_target(device-bundle)
  add_dependencies(device-bundle longstream longstream-bench longstream-op-perf runtime_tests op_tests model_tests)
  add_test(NAME DeviceBundle.PackCheckAndQuickCheckOnLavapipe
           COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/device/bundle_test.sh" "${PROJECT_SOURCE_DIR}" "${PROJECT_BINARY_DIR}"
                   "${LONGSTREAM_GOLDEN_DIR}")
  set_tests_properties(DeviceBundle.PackCheckAndQuickCheckOnLavapipe PROPERTIES LABELS device-bundle TIMEOUT 1200)
endif()

# The installed package (label install): `cmake --install` into a temporary prefix, examples/
# built against it alone and checked against the installed CLI, and the README's C++
# example through pkg-config (tests/install/install_test.py).
if(TARGET longstream_vk AND TARGET longstream AND LONGSTREAM_WITH_OPENCV)
  find_package(Python3 REQUIRED COMPONENTS Interpreter)
  add_test(NAME Install.ExampleAgainstInstalledPackage
           COMMAND "${Python3_EXECUTABLE}" "${CMAKE_CURRENT_SOURCE_DIR}/install/install_test.py"
                   --build "${PROJECT_BINARY_DIR}" --source "${PROJECT_SOURCE_DIR}" --cxx "${CMAKE_CXX_COMPILER}"
                   --work "${PROJECT_BINARY_DIR}/test_tmp/install")
  set_tests_properties(Install.ExampleAgainstInstalledPackage PROPERTIES LABELS install TIMEOUT 300)
endif()

# The documented Slurm job-array script (docs/examples/slurm/) on a one-node cluster started
# by the test from Debian's slurm-wlm and munge (label scheduler; skipped, exit 77, where they
# are not installed, unless CI=true or LONGSTREAM_REQUIRE_SLURM=1): tests/scheduler/slurm_job_array_test.py.
if(TARGET longstream AND LONGSTREAM_WITH_OPENCV)
  find_package(Python3 REQUIRED COMPONENTS Interpreter)
  add_test(NAME Scheduler.SlurmJobArray
           COMMAND "${Python3_EXECUTABLE}" -B "${CMAKE_CURRENT_SOURCE_DIR}/scheduler/slurm_job_array_test.py"
                   --build "${PROJECT_BINARY_DIR}" --source "${PROJECT_SOURCE_DIR}" --golden "${LONGSTREAM_GOLDEN_DIR}"
                   --work "${PROJECT_BINARY_DIR}/test_tmp/slurm_job_array")
  # Its jobs keep both cores busy.
  set_tests_properties(Scheduler.SlurmJobArray PROPERTIES LABELS scheduler TIMEOUT 1200 COST 900 SKIP_RETURN_CODE 77
                       PROCESSORS 2 ENVIRONMENT "LONGSTREAM_VALIDATION=1")
endif()

# MCAP recordings and the Foxglove feed against independent readers from PyPI (label robotics).
if(TARGET longstream AND LONGSTREAM_WITH_OPENCV)
  add_subdirectory(robotics)
endif()

# Every embedded SPIR-V module through spirv-val, the real cooperative-matrix variants named
# (no CI device can run them; cmake/SpirvValidate.cmake): the NV ones always, every KHR one
# where the KHR compiler is configured (cmake/KhrShaderCompiler.cmake), with its spirv-val.
find_program(SPIRV_VAL spirv-val)
find_program(SPIRV_DIS spirv-dis)
set(khr_modules "")
if(LONGSTREAM_KHR_COMPILER)
  get_property(khr_modules GLOBAL PROPERTY LONGSTREAM_KHR_COOPMAT_MODULES)
endif()
list(JOIN khr_modules "," khr_modules)
add_test(NAME Shaders.SpirvValidates
         COMMAND "${CMAKE_COMMAND}" "-DSPIRV_VAL=${SPIRV_VAL}" "-DSPIRV_DIS=${SPIRV_DIS}"
                 "-DDIR=${PROJECT_BINARY_DIR}/shaders/spirv"
                 "-DREQUIRED=coopmat_selftest,linear_coopmat,linear_coopmat_f16w,attention_flash,attention_flash_f16kv,attention_flash_i8kv"
                 "-DKHR=${khr_modules}" "-DKHR_VAL=${LONGSTREAM_SPIRV_VAL_KHR_FOUND}"
                 -P "${PROJECT_SOURCE_DIR}/cmake/SpirvValidate.cmake")

# libFuzzer targets (clang only, off by default).
if(LONGSTREAM_FUZZ)
  add_subdirectory(fuzz)
endif()

# The layer rule of docs/architecture.md, checked: every #include against its table (and the
# check itself against planted forbidden edges).
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME Layers.IncludeRules
         COMMAND "${Python3_EXECUTABLE}" "${CMAKE_CURRENT_SOURCE_DIR}/layers/include_rules.py" "${PROJECT_SOURCE_DIR}")
add_test(NAME Layers.IncludeRulesFindForbiddenEdges
         COMMAND "${Python3_EXECUTABLE}" "${CMAKE_CURRENT_SOURCE_DIR}/layers/include_rules.py" --self-test
                 "${PROJECT_SOURCE_DIR}")
