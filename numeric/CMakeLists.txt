# float <-> half / bfloat16 conversions and int8 row quantisation, header-only. They live here, outside graph/
# and engine/, because both the device tensors (longstream_graph) and the host-side
# weight code (longstream_host, which must not depend on graph/ or Vulkan) need the
# same bit-exact rounding; this target is the one thing both link for it.
add_library(longstream_float16 INTERFACE)
target_include_directories(longstream_float16 INTERFACE "${PROJECT_SOURCE_DIR}")
