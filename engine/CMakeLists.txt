# Host-side engine code (no Vulkan): weights, config, checkpoint conversion,
# preprocessing, pose geometry, evaluation metrics.
file(GLOB_RECURSE host_sources CONFIGURE_DEPENDS
     version.cpp weights/*.cpp convert/*.cpp preprocess/*.cpp pose/*.cpp eval/*.cpp tables/*.cpp random/*.cpp)
add_library(longstream_host STATIC ${host_sources})
target_include_directories(longstream_host PUBLIC "${PROJECT_SOURCE_DIR}" "${PROJECT_SOURCE_DIR}/include")
target_link_libraries(longstream_host PUBLIC nlohmann_json::nlohmann_json glm::glm
                      PRIVATE longstream_float16 longstream_warnings)
target_compile_definitions(longstream_host PUBLIC LONGSTREAM_VERSION="${PROJECT_VERSION}")

# The LongStream network on the device, built on graph/ (never Vulkan directly).
file(GLOB_RECURSE device_sources CONFIGURE_DEPENDS model/*.cpp stream/*.cpp)
if(device_sources)
  add_library(longstream_engine STATIC ${device_sources})
  target_link_libraries(longstream_engine PUBLIC longstream_host longstream_graph
                        PRIVATE longstream_float16 longstream_warnings)
else()
  add_library(longstream_engine INTERFACE)
  target_link_libraries(longstream_engine INTERFACE longstream_host longstream_graph)
endif()
