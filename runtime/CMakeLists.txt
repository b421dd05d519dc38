# Vulkan: instance, device choice and limits, memory, pipelines, command submission.
file(GLOB runtime_sources CONFIGURE_DEPENDS *.cpp)
add_library(longstream_runtime STATIC ${runtime_sources})
target_include_directories(longstream_runtime PUBLIC "${PROJECT_SOURCE_DIR}")
target_link_libraries(longstream_runtime PUBLIC Vulkan::Vulkan longstream_shaders Threads::Threads
                      PRIVATE longstream_warnings)
