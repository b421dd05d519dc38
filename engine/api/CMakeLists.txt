# The public C++ API (include/longstream/) over the engine: compiled once, linked into the
# shared library longstream_vk and, with the static engine libraries, into api_tests (so
# that the tests can compare with the engine's own sessions in one process).
file(GLOB api_sources CONFIGURE_DEPENDS *.cpp)
add_library(longstream_api_objects OBJECT ${api_sources})
target_include_directories(longstream_api_objects PUBLIC "${PROJECT_SOURCE_DIR}/include")
target_link_libraries(longstream_api_objects PUBLIC longstream_engine PRIVATE longstream_warnings)
set_target_properties(longstream_api_objects PROPERTIES POSITION_INDEPENDENT_CODE ON CXX_VISIBILITY_PRESET hidden
                      VISIBILITY_INLINES_HIDDEN ON)

# Exports only what LONGSTREAM_API marks (include/longstream/export.hpp); the engine, its
# Vulkan use and the C++ library's template copies stay inside (api.map). Needs only the
# Vulkan loader at run time.
add_library(longstream_vk SHARED $<TARGET_OBJECTS:longstream_api_objects>)
add_library(longstream_vk::longstream_vk ALIAS longstream_vk)
target_link_libraries(longstream_vk PRIVATE longstream_engine)
target_include_directories(longstream_vk INTERFACE $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
                           $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(longstream_vk INTERFACE cxx_std_17)
target_link_options(longstream_vk PRIVATE "LINKER:--version-script=${CMAKE_CURRENT_SOURCE_DIR}/api.map"
                    "LINKER:--no-undefined")
set_target_properties(longstream_vk PROPERTIES
  VERSION ${PROJECT_VERSION}
  SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR}
  LINK_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/api.map"
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)
