# Benchmark harness: op throughput (perf mode) and model FPS.
file(GLOB bench_sources CONFIGURE_DEPENDS *.cpp)
foreach(src IN LISTS bench_sources)
  get_filename_component(name "${src}" NAME_WE)
  add_executable(${name} "${src}")
  target_link_libraries(${name} PRIVATE longstream_engine longstream_warnings)
endforeach()
