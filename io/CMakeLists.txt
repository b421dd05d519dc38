# The io layer between the engine and the front ends (cli/, python/, benchmarks/):
#   options/  command-line declarations shared by the CLI and the benchmark harness
#   formats/  file formats in plain C++ (npy, PLY, COLMAP, pose texts, JSON lines, ...)
#   sources/  frame sources: image folders, videos, cameras and streams (OpenCV)
#   writers/  a run folder's writers and the formats written through OpenCV or tinygltf
# docs/architecture.md has the rules; ctest Layers.IncludeRules checks them.
add_library(longstream_options STATIC options/args.cpp options/bash_completion.cpp options/device_options.cpp options/session_options.cpp)
target_include_directories(longstream_options PUBLIC "${PROJECT_SOURCE_DIR}")
target_link_libraries(longstream_options PUBLIC longstream_engine PRIVATE longstream_warnings)

file(GLOB format_sources CONFIGURE_DEPENDS formats/*.cpp)
add_library(longstream_formats STATIC ${format_sources})
target_include_directories(longstream_formats PUBLIC "${PROJECT_SOURCE_DIR}")
# MCAP chunk compression: Debian's liblz4-dev and libzstd-dev.
find_package(PkgConfig REQUIRED)
pkg_check_modules(LZ4 REQUIRED IMPORTED_TARGET liblz4)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
target_link_libraries(longstream_formats PUBLIC longstream_host PRIVATE longstream_warnings PkgConfig::LZ4 PkgConfig::ZSTD)

if(LONGSTREAM_WITH_OPENCV)
  longstream_find_opencv(core imgproc imgcodecs videoio)
  find_package(TinyGLTF REQUIRED)  # Debian's libtinygltf-dev: the .glb export (a shared library there)
  file(GLOB io_sources CONFIGURE_DEPENDS sources/*.cpp writers/*.cpp)
  add_library(longstream_io STATIC ${io_sources})
  target_include_directories(longstream_io PUBLIC "${PROJECT_SOURCE_DIR}" ${OpenCV_INCLUDE_DIRS})
  target_link_libraries(longstream_io PUBLIC longstream_formats longstream_host ${OpenCV_LIBS} Threads::Threads
                        PRIVATE TinyGLTF::TinyGLTF longstream_warnings)
endif()
# The Python module links them into a shared object.
foreach(lib longstream_options longstream_formats longstream_io)
  if(TARGET ${lib})
    set_target_properties(${lib} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  endif()
endforeach()
