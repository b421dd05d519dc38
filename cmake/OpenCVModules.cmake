# longstream_find_opencv(<module>...): OpenCV's modules (core, imgproc, ...) as the
# variables OpenCV_INCLUDE_DIRS and OpenCV_LIBS in the caller's scope.
#
# Through OpenCVConfig.cmake where there is one (other distributions; Debian's libopencv-dev),
# else from the headers and libraries of the module packages alone: Debian's
# libopencv-<module>-dev ship no CMake or pkg-config file, and libopencv-dev would pull in
# every module (viz with VTK, contrib, dnn, ...) for the four the engine uses.
function(longstream_find_opencv)
  find_package(OpenCV QUIET COMPONENTS ${ARGN})
  if(OpenCV_FOUND)
    set(OpenCV_INCLUDE_DIRS "${OpenCV_INCLUDE_DIRS}" PARENT_SCOPE)
    set(OpenCV_LIBS "${OpenCV_LIBS}" PARENT_SCOPE)
    return()
  endif()
  find_path(LONGSTREAM_OPENCV_INCLUDE_DIR opencv2/core.hpp PATH_SUFFIXES opencv4
            DOC "OpenCV 4's include directory (the one holding opencv2/)")
  if(NOT LONGSTREAM_OPENCV_INCLUDE_DIR)
    message(FATAL_ERROR "OpenCV not found: no OpenCVConfig.cmake and no opencv2/core.hpp "
                        "(Debian: apt-get install libopencv-core-dev libopencv-imgproc-dev "
                        "libopencv-imgcodecs-dev libopencv-videoio-dev)")
  endif()
  set(libs "")
  foreach(module IN LISTS ARGN)
    set(target longstream_opencv_${module})
    if(NOT TARGET ${target})
      find_library(LONGSTREAM_OPENCV_${module}_LIBRARY opencv_${module})
      if(NOT LONGSTREAM_OPENCV_${module}_LIBRARY OR NOT EXISTS "${LONGSTREAM_OPENCV_INCLUDE_DIR}/opencv2/${module}.hpp")
        message(FATAL_ERROR "OpenCV module ${module} not found (Debian: apt-get install libopencv-${module}-dev)")
      endif()
      add_library(${target} UNKNOWN IMPORTED GLOBAL)
      set_target_properties(${target} PROPERTIES IMPORTED_LOCATION "${LONGSTREAM_OPENCV_${module}_LIBRARY}"
                            INTERFACE_INCLUDE_DIRECTORIES "${LONGSTREAM_OPENCV_INCLUDE_DIR}")
      message(STATUS "OpenCV ${module}: ${LONGSTREAM_OPENCV_${module}_LIBRARY} (no OpenCVConfig.cmake)")
    endif()
    list(APPEND libs ${target})
  endforeach()
  set(OpenCV_INCLUDE_DIRS "${LONGSTREAM_OPENCV_INCLUDE_DIR}" PARENT_SCOPE)
  set(OpenCV_LIBS "${libs}" PARENT_SCOPE)
endfunction()
