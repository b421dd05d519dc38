# The longstream executable. Only cli/ touches images, video and the terminal (OpenCV).
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs videoio)
file(GLOB_RECURSE cli_sources CONFIGURE_DEPENDS *.cpp)
add_executable(longstream ${cli_sources})
target_include_directories(longstream PRIVATE "${PROJECT_SOURCE_DIR}" ${OpenCV_INCLUDE_DIRS})
target_link_libraries(longstream PRIVATE longstream_engine ${OpenCV_LIBS} Threads::Threads
                      longstream_warnings)
