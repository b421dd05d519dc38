# libFuzzer targets for the parsers of untrusted files. Built only with
# -DLONGSTREAM_FUZZ=ON and clang (CMakePresets.json preset "fuzz"); never part of the
# default build. Each target compiles the parser sources itself, so that they carry the
# fuzzer's coverage instrumentation. Run e.g.
#   build-fuzz/tests/fuzz/safetensors_header_fuzzer -max_total_time=60 /tmp/corpus tests/fuzz/seeds/safetensors
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "LONGSTREAM_FUZZ needs clang with libFuzzer (configure with -DCMAKE_CXX_COMPILER=clang++)")
endif()

set(fuzz_flags -fsanitize=fuzzer,address,undefined -fno-omit-frame-pointer)
set(src "${PROJECT_SOURCE_DIR}/engine")
set(weights_sources ${src}/weights/safetensors.cpp ${src}/weights/mapped_file.cpp)
set(convert_sources ${src}/convert/zip_archive.cpp ${src}/convert/crc32.cpp ${src}/convert/unpickler.cpp
                    ${src}/convert/pickle_value.cpp ${src}/convert/torch_checkpoint.cpp)

function(longstream_fuzzer name)
  add_executable(${name} ${ARGN})
  target_include_directories(${name} PRIVATE "${PROJECT_SOURCE_DIR}")
  target_compile_options(${name} PRIVATE ${fuzz_flags})
  target_link_options(${name} PRIVATE ${fuzz_flags})
  target_link_libraries(${name} PRIVATE nlohmann_json::nlohmann_json longstream_float16 longstream_warnings)
endfunction()

longstream_fuzzer(safetensors_header_fuzzer safetensors_header_fuzzer.cpp ${weights_sources})
longstream_fuzzer(torch_pickle_fuzzer torch_pickle_fuzzer.cpp ${convert_sources} ${weights_sources})
longstream_fuzzer(torch_checkpoint_fuzzer torch_checkpoint_fuzzer.cpp ${convert_sources} ${weights_sources})
add_custom_target(fuzzers DEPENDS safetensors_header_fuzzer torch_pickle_fuzzer torch_checkpoint_fuzzer)
