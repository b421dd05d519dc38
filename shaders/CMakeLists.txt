longstream_embed_shaders(longstream_shaders "${CMAKE_CURRENT_SOURCE_DIR}")
