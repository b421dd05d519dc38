# Tensors, typed ops, graph building, memory planning, recording into commands.
file(GLOB_RECURSE graph_sources CONFIGURE_DEPENDS *.cpp)
add_library(longstream_graph STATIC ${graph_sources})
target_include_directories(longstream_graph PUBLIC "${PROJECT_SOURCE_DIR}")
target_link_libraries(longstream_graph PUBLIC longstream_runtime PRIVATE longstream_float16 longstream_warnings)
