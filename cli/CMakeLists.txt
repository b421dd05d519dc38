# The longstream executable: the commands, progress, signals and the viewer (the io layer, io/, reads and writes the files).
# Everything but main.cpp is an object library so cli_tests can link the same code
# (commands self-register through static objects, which a static library would drop).
if(LONGSTREAM_WITH_OPENCV)
  file(GLOB_RECURSE cli_sources CONFIGURE_DEPENDS *.cpp)
  list(REMOVE_ITEM cli_sources "${CMAKE_CURRENT_SOURCE_DIR}/main.cpp")
  list(FILTER cli_sources EXCLUDE REGEX "/without_opencv/")
  add_library(longstream_cli_objects OBJECT ${cli_sources})
  target_include_directories(longstream_cli_objects PUBLIC "${PROJECT_SOURCE_DIR}")
  target_link_libraries(longstream_cli_objects PUBLIC longstream_engine longstream_options longstream_io Threads::Threads
                        PRIVATE longstream_warnings)
  # The viewer (longstream view, run --view): HTTP through Debian's cpp-httplib, its page
  # (cli/viewer/page/) embedded in the binary; three.js is read from libjs-three at run time.
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(CPP_HTTPLIB REQUIRED cpp-httplib)
  file(GLOB viewer_page_files CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/viewer/page/*")
  set(viewer_page_cpp "${CMAKE_CURRENT_BINARY_DIR}/viewer_page_assets.cpp")
  add_custom_command(OUTPUT "${viewer_page_cpp}"
                     COMMAND "${CMAKE_COMMAND}" "-DOUTPUT=${viewer_page_cpp}" "-DNAMESPACE=longstream::cli::viewer"
                             "-DDIR=${CMAKE_CURRENT_SOURCE_DIR}/viewer/page" -P "${PROJECT_SOURCE_DIR}/cmake/EmbedFiles.cmake"
                     DEPENDS ${viewer_page_files} "${PROJECT_SOURCE_DIR}/cmake/EmbedFiles.cmake"
                     COMMENT "Embedding the viewer page" VERBATIM)
  target_sources(longstream_cli_objects PRIVATE "${viewer_page_cpp}")
  # httplib's flags (its TLS/compression defines) only where httplib.h is included.
  set_source_files_properties(viewer/viewer_server.cpp PROPERTIES COMPILE_OPTIONS "${CPP_HTTPLIB_CFLAGS}")
  target_link_libraries(longstream_cli_objects PRIVATE ${CPP_HTTPLIB_LINK_LIBRARIES})
  # The Foxglove feed (run --foxglove): WebSocket through Debian's websocketpp on standalone
  # asio (libwebsocketpp-dev, libasio-dev; header-only). websocketpp 0.8 is not C++20, so its
  # one file is built as C++17 (cli/foxglove/websocket_server.hpp says what that allows).
  find_path(WEBSOCKETPP_INCLUDE_DIR websocketpp/server.hpp)
  find_path(ASIO_INCLUDE_DIR asio.hpp)
  if(NOT WEBSOCKETPP_INCLUDE_DIR OR NOT ASIO_INCLUDE_DIR)
    message(FATAL_ERROR "the Foxglove feed needs libwebsocketpp-dev and libasio-dev (apt-get install them)")
  endif()
  set_source_files_properties(foxglove/websocket_server.cpp PROPERTIES COMPILE_OPTIONS "-std=c++17")
else()
  # The commands that need no images, and run/eval/example as one clear error each.
  add_library(longstream_cli_objects OBJECT command_registry.cpp commands/convert.cpp commands/devices.cpp
              commands/verify.cpp without_opencv/image_commands.cpp)
  # (no viewer either: `view` answers with the same one-line error)
  target_include_directories(longstream_cli_objects PUBLIC "${PROJECT_SOURCE_DIR}")
  target_link_libraries(longstream_cli_objects PUBLIC longstream_engine longstream_options Threads::Threads
                        PRIVATE longstream_warnings)
endif()
add_executable(longstream main.cpp)
target_link_libraries(longstream PRIVATE longstream_cli_objects longstream_warnings)
