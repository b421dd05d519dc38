# libFuzzer targets for the parsers of untrusted files. Built only with
# -DLONGSTREAM_FUZZ=ON and clang (CMakePresets.json preset "fuzz"); never part of the
# default build. The parser sources are compiled here (once per group, shared by the
# fuzzers), so that they carry the fuzzer's coverage instrumentation, and with
# FUZZING_BUILD_MODE_UNSAFE_FOR_PRODUCTION, which makes the ZIP reader skip CRC-32
# checks (mutated entries would otherwise never get past them). Build and run, e.g.
#   cmake --preset fuzz && cmake --build --preset fuzz
#   build-fuzz/tests/fuzz/torch_checkpoint_fuzzer -max_total_time=60 /tmp/corpus tests/fuzz/seeds/torch_checkpoint
# (the first folder receives new inputs; the seed folders are only read). .ci/run
# fuzzes every target briefly: .ci/fuzz.sh. Each target <name>_fuzzer has
# tests/fuzz/seeds/<name>/ and tests/fuzz/regressions/<name>/, both replayed by
# host_tests (tests/host/fuzz_regression_test.cpp).
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "LONGSTREAM_FUZZ needs clang with libFuzzer (configure with -DCMAKE_CXX_COMPILER=clang++)")
endif()

# UBSan reports are fatal (libFuzzer then saves the input), not just printed.
set(sanitizers address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
set(fuzz_flags -fsanitize=fuzzer,${sanitizers})
set(src "${PROJECT_SOURCE_DIR}/engine")
set(weights_sources ${src}/weights/safetensors.cpp ${src}/weights/mapped_file.cpp)
set(convert_sources ${src}/convert/zip_archive.cpp ${src}/convert/crc32.cpp ${src}/convert/unpickler.cpp
                    ${src}/convert/pickle_value.cpp ${src}/convert/torch_checkpoint.cpp)
set(model_config_sources ${src}/weights/model_config.cpp ${src}/weights/model_config_fields.cpp
                         ${src}/weights/config_object.cpp)
set(checkpoint_sources ${src}/stream/checkpoint_file.cpp ${src}/convert/crc32.cpp)
set(calibration_sources ${src}/pose/calibration_file.cpp ${src}/preprocess/intrinsics_mapping.cpp)
set(eval_input_sources ${src}/eval/trajectory_files.cpp ${src}/pose/rotation.cpp ${src}/eval/eval_grid.cpp
                       ${src}/eval/depth_metrics.cpp ${src}/eval/gt_point_cloud.cpp ${src}/eval/point_cloud_metrics.cpp
                       ${src}/eval/kd_tree.cpp ${src}/random/numpy_generator.cpp ${src}/eval/ply_reader.cpp
                       ${src}/eval/npy_reader.cpp)

# Instrumented parser objects (no libFuzzer main: -fsanitize=fuzzer-no-link).
function(longstream_fuzz_objects name)
  add_library(${name} OBJECT ${ARGN})
  target_include_directories(${name} PRIVATE "${PROJECT_SOURCE_DIR}")
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer-no-link,${sanitizers})
  target_compile_definitions(${name} PRIVATE FUZZING_BUILD_MODE_UNSAFE_FOR_PRODUCTION)
  target_link_libraries(${name} PRIVATE nlohmann_json::nlohmann_json longstream_float16 longstream_warnings)
endfunction()
longstream_fuzz_objects(longstream_fuzz_weights ${weights_sources})
longstream_fuzz_objects(longstream_fuzz_convert ${convert_sources})
longstream_fuzz_objects(longstream_fuzz_model_config ${model_config_sources})
longstream_fuzz_objects(longstream_fuzz_eval_inputs ${eval_input_sources})
longstream_fuzz_objects(longstream_fuzz_calibration ${calibration_sources})
longstream_fuzz_objects(longstream_fuzz_checkpoint ${checkpoint_sources})

# longstream_fuzzer(<name> <object libraries>...): <name>_fuzzer from <name>_fuzzer.cpp,
# whose entry function longstream::fuzz::<name> fuzz_main.cpp drives.
function(longstream_fuzzer name)
  add_executable(${name}_fuzzer fuzz_main.cpp ${name}_fuzzer.cpp)
  foreach(objects IN LISTS ARGN)
    target_sources(${name}_fuzzer PRIVATE $<TARGET_OBJECTS:${objects}>)
  endforeach()
  target_include_directories(${name}_fuzzer PRIVATE "${PROJECT_SOURCE_DIR}")
  target_compile_definitions(${name}_fuzzer PRIVATE LONGSTREAM_FUZZ_ENTRY=${name}
                             FUZZING_BUILD_MODE_UNSAFE_FOR_PRODUCTION)
  target_compile_options(${name}_fuzzer PRIVATE ${fuzz_flags})
  target_link_options(${name}_fuzzer PRIVATE ${fuzz_flags})
  target_link_libraries(${name}_fuzzer PRIVATE nlohmann_json::nlohmann_json longstream_float16 longstream_warnings)
  set_property(GLOBAL APPEND PROPERTY longstream_fuzzers ${name}_fuzzer)
endfunction()

longstream_fuzzer(safetensors_header longstream_fuzz_weights)
longstream_fuzzer(torch_pickle longstream_fuzz_convert longstream_fuzz_weights)
longstream_fuzzer(torch_checkpoint longstream_fuzz_convert longstream_fuzz_weights)
longstream_fuzzer(model_config longstream_fuzz_model_config longstream_fuzz_weights)
longstream_fuzzer(eval_inputs longstream_fuzz_eval_inputs)
longstream_fuzzer(calibration_file longstream_fuzz_calibration)
longstream_fuzzer(checkpoint_file longstream_fuzz_checkpoint)

get_property(all_fuzzers GLOBAL PROPERTY longstream_fuzzers)
add_custom_target(fuzzers DEPENDS ${all_fuzzers})
