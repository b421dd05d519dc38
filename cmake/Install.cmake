# `cmake --install BUILD --prefix P`: the shared library of the public API with its headers,
# a CMake package (find_package(longstream_vk) -> longstream_vk::longstream_vk) and a
# pkg-config file (longstream-vk), and the executables (docs/api.md, "Installing").
include(CMakePackageConfigHelpers)

if(TARGET longstream)
  install(TARGETS longstream RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
if(TARGET longstream-bench)
  install(TARGETS longstream-bench RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()

if(TARGET longstream_vk)
  set(package_dir "${CMAKE_INSTALL_LIBDIR}/cmake/longstream_vk")
  install(TARGETS longstream_vk EXPORT longstream_vkTargets
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} NAMELINK_COMPONENT Unspecified)
  install(DIRECTORY "${PROJECT_SOURCE_DIR}/include/longstream" DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
          FILES_MATCHING PATTERN "*.hpp")
  install(EXPORT longstream_vkTargets NAMESPACE longstream_vk:: DESTINATION "${package_dir}")
  configure_package_config_file("${PROJECT_SOURCE_DIR}/cmake/longstream_vkConfig.cmake.in"
                                "${PROJECT_BINARY_DIR}/longstream_vkConfig.cmake" INSTALL_DESTINATION "${package_dir}")
  # 0.x: a new minor version may change the API.
  write_basic_package_version_file("${PROJECT_BINARY_DIR}/longstream_vkConfigVersion.cmake"
                                   COMPATIBILITY SameMinorVersion)
  install(FILES "${PROJECT_BINARY_DIR}/longstream_vkConfig.cmake" "${PROJECT_BINARY_DIR}/longstream_vkConfigVersion.cmake"
          DESTINATION "${package_dir}")
  # The prefix relative to the .pc file: right for any --prefix given at install time.
  file(RELATIVE_PATH pc_to_prefix "/p/${CMAKE_INSTALL_LIBDIR}/pkgconfig" "/p")
  string(REGEX REPLACE "/$" "" pc_to_prefix "${pc_to_prefix}")
  configure_file("${PROJECT_SOURCE_DIR}/cmake/longstream-vk.pc.in" "${PROJECT_BINARY_DIR}/longstream-vk.pc" @ONLY)
  install(FILES "${PROJECT_BINARY_DIR}/longstream-vk.pc" DESTINATION "${CMAKE_INSTALL_LIBDIR}/pkgconfig")
endif()
