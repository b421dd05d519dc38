# Turns one SPIR-V binary into a C++ array of 32-bit words (little-endian host assumed,
# as SPIR-V words are stored in host order by glslangValidator).
file(READ "${SPV}" hex HEX)
string(LENGTH "${hex}" hex_len)
math(EXPR words "${hex_len} / 8")
string(REGEX REPLACE "([0-9a-f][0-9a-f])([0-9a-f][0-9a-f])([0-9a-f][0-9a-f])([0-9a-f][0-9a-f])"
       "0x\\4\\3\\2\\1u," body "${hex}")
file(WRITE "${CPP}" "#include <cstddef>\n#include <cstdint>\nnamespace longstream::shaders {\n"
     "extern const uint32_t spv_${NAME}[];\nextern const size_t spv_${NAME}_words;\n"
     "const uint32_t spv_${NAME}[] = {${body}};\nconst size_t spv_${NAME}_words = ${words};\n}\n")
