# The Debian package (`cpack -G DEB --config BUILD/CPackConfig.cmake`, docs/install.md):
# longstream-vk_<version>_<arch>.deb with everything cmake/Install.cmake installs, the Python
# module under /usr/lib/python3/dist-packages, man pages generated from --help by help2man
# and bash completion generated from the option declarations. The man pages and completion
# scripts are built (and installed by `cmake --install`) with the executables.
# ctest Package.InstallsInChroot (tests/package/) installs it in a Debian 12 chroot.

# --- Bash completion: `longstream completion bash`, `longstream-bench --completion bash`
set(longstream_completion_dir "${PROJECT_BINARY_DIR}/completion")
set(longstream_completion_files "")
# completion_script(TARGET ARG...): completion/TARGET from `TARGET ARG...`.
function(completion_script target)
  set(output "${longstream_completion_dir}/${target}")
  add_custom_command(OUTPUT "${output}"
                     COMMAND "${CMAKE_COMMAND}" -E make_directory "${longstream_completion_dir}"
                     COMMAND "${CMAKE_COMMAND}" "-DOUTPUT=${output}" "-DCOMMAND=$<TARGET_FILE:${target}>;${ARGN}"
                             -P "${PROJECT_SOURCE_DIR}/cmake/CommandOutput.cmake"
                     DEPENDS ${target} "${PROJECT_SOURCE_DIR}/cmake/CommandOutput.cmake"
                     COMMENT "Generating the bash completion of ${target}" VERBATIM)
  set(longstream_completion_files ${longstream_completion_files} "${output}" PARENT_SCOPE)
endfunction()
# (an OpenCV-free build has no `completion` command: its image commands answer no --help)
if(TARGET longstream AND LONGSTREAM_WITH_OPENCV)
  completion_script(longstream completion bash)
endif()
if(TARGET longstream-bench)
  completion_script(longstream-bench --completion bash)
endif()
if(longstream_completion_files)
  add_custom_target(bash_completion ALL DEPENDS ${longstream_completion_files})
  install(FILES ${longstream_completion_files} DESTINATION "${CMAKE_INSTALL_DATADIR}/bash-completion/completions"
          OPTIONAL)  # not built by `--target longstream` alone
endif()

# --- Man pages: help2man (Debian's help2man) on every command's --help
find_program(LONGSTREAM_HELP2MAN help2man)
find_program(LONGSTREAM_GZIP gzip)
if(TARGET longstream AND LONGSTREAM_WITH_OPENCV AND LONGSTREAM_HELP2MAN AND LONGSTREAM_GZIP)
  set(man_dir "${PROJECT_BINARY_DIR}/man")
  set(man_stamp "${PROJECT_BINARY_DIR}/man.stamp")
  set(man_bench "")
  if(TARGET longstream-bench)
    set(man_bench "$<TARGET_FILE:longstream-bench>")
  endif()
  add_custom_command(OUTPUT "${man_stamp}"
                     COMMAND "${CMAKE_COMMAND}" "-DHELP2MAN=${LONGSTREAM_HELP2MAN}" "-DGZIP=${LONGSTREAM_GZIP}"
                             "-DLONGSTREAM=$<TARGET_FILE:longstream>" "-DBENCH=${man_bench}"
                             "-DVERSION=${PROJECT_VERSION}" "-DOUT_DIR=${man_dir}"
                             -P "${PROJECT_SOURCE_DIR}/cmake/ManPages.cmake"
                     COMMAND "${CMAKE_COMMAND}" -E touch "${man_stamp}"
                     DEPENDS longstream $<TARGET_NAME_IF_EXISTS:longstream-bench>
                             "${PROJECT_SOURCE_DIR}/cmake/ManPages.cmake" "${PROJECT_SOURCE_DIR}/cmake/CommandOutput.cmake"
                     COMMENT "Generating the man pages with help2man" VERBATIM)
  add_custom_target(man_pages ALL DEPENDS "${man_stamp}")
  install(DIRECTORY "${man_dir}/" DESTINATION "${CMAKE_INSTALL_MANDIR}/man1" OPTIONAL FILES_MATCHING PATTERN "*.1.gz")
  message(STATUS "Man pages: ON (${LONGSTREAM_HELP2MAN})")
elseif(TARGET longstream AND LONGSTREAM_WITH_OPENCV)
  message(STATUS "Man pages: OFF (no help2man; Debian: help2man)")
endif()

# --- The package
# Debian's Python finds modules of /usr under lib/python3/dist-packages, whatever the
# build's own install folder for the module (python/CMakeLists.txt): a second rule, in a
# component that only the package installs.
if(TARGET longstream_python)
  install(TARGETS longstream_python LIBRARY DESTINATION lib/python3/dist-packages
          COMPONENT deb_python EXCLUDE_FROM_ALL)
endif()
set(LONGSTREAM_PACKAGE_MAINTAINER "longstream-vk developers <longstream-vk@example.org>" CACHE STRING
    "Maintainer field of the Debian package")
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME longstream-vk)
set(CPACK_PACKAGE_VERSION "${PROJECT_VERSION}")
set(CPACK_PACKAGE_VENDOR "longstream-vk")
set(CPACK_PACKAGE_CONTACT "${LONGSTREAM_PACKAGE_MAINTAINER}")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "LongStream streaming 3D reconstruction on Vulkan")
# (the long description: lines under 80 columns, as Debian's policy asks)
set(CPACK_PACKAGE_DESCRIPTION
    "Camera poses, depth and point clouds from image folders, videos, cameras and
streams, frame by frame, with the LongStream streaming visual-geometry model on
any Vulkan 1.3 device (a GPU, or Mesa's lavapipe on the CPU). The longstream
and longstream-bench commands, the shared library of the C++ API with its
headers, CMake package and pkg-config file, and the longstream Python module.")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_STRIP_FILES ON)
# The default component (executables, library, headers, man pages, completion) and the
# module's Debian location; not the `python` component (the build's own module folder).
set(CPACK_INSTALL_CMAKE_PROJECTS "${PROJECT_BINARY_DIR};${PROJECT_NAME};Unspecified;/")
if(TARGET longstream_python)
  list(APPEND CPACK_INSTALL_CMAKE_PROJECTS "${PROJECT_BINARY_DIR};${PROJECT_NAME};deb_python;/")
endif()
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
# Depends: the shared libraries' packages (dpkg-shlibdeps), and for the module the
# interpreter it was built for and NumPy.
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
if(TARGET longstream_python)
  math(EXPR python_next_minor "${Python3_VERSION_MINOR} + 1")
  set(CPACK_DEBIAN_PACKAGE_DEPENDS
      "python3 (>= ${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}), python3 (<< ${Python3_VERSION_MAJOR}.${python_next_minor}), python3-numpy")
endif()
# A Vulkan driver: Mesa's lavapipe runs on any CPU where no GPU driver is installed;
# three.js for the viewer (`longstream view`, `run --view`).
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "mesa-vulkan-drivers, libjs-three")
include(CPack)

# ctest Package.InstallsInChroot (label package): cpack, then `apt-get install
# ./longstream-vk_*.deb` in a minimal Debian 12 chroot and a new user's first commands there
# (tests/package/install_in_chroot.sh). Needs root and debootstrap, else skipped (a failure
# under CI=true); the chroot is cached as a tar in $LONGSTREAM_CHROOT_CACHE where set. Here,
# not in tests/, because it needs the Python module's target.
if(LONGSTREAM_BUILD_TESTS AND TARGET longstream AND TARGET longstream-bench AND TARGET longstream_python
   AND LONGSTREAM_WITH_OPENCV)
  add_test(NAME Package.InstallsInChroot
           COMMAND bash "${PROJECT_SOURCE_DIR}/tests/package/install_in_chroot.sh" "${PROJECT_BINARY_DIR}")
  # COST: the longest test; started first so that ctest -j2 runs the short ones beside it.
  set_tests_properties(Package.InstallsInChroot PROPERTIES LABELS package SKIP_RETURN_CODE 77 TIMEOUT 1800 COST 1000)
endif()
