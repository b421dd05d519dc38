# Compiles GLSL compute shaders to SPIR-V with glslangValidator, embeds them, and
# generates their typed C++ interface (shaders/shader_interface.hpp in the build tree).
#
# Every shaders/*.comp is one shader family. One optional line declares its variants:
#   // variants: <suffix>=<DEFINE> [<suffix>=<DEFINE>|<suffix>=<DEFINE> ...]
# Each item is an independent axis; every combination is compiled (defines set to 1),
# named "<stem>[_<suffix>...]" with the suffixes in declared order. Pairs joined by '|' are
# one axis of alternatives: none of them, or exactly one (emu=COOPMAT_EMULATED|khr=COOPMAT_KHR
# gives the NV, emulated and KHR fragments). In C++ a variant is chosen by name, e.g.
# shaders::attention_tiled::id({.nosg = true, .f16kv = true}), so a misspelt variant fails
# the build; two alternatives of one axis set at once is a std::logic_error.
# A variant defining COOPMAT_KHR is compiled by the KHR compiler (cmake/KhrShaderCompiler.cmake);
# without one its table entry is empty (no words) and shaders::kKhrModulesBuilt is false.
#
# From the shader and the files it includes, the generator also reads
#   layout(local_size_x_id = 0) in;                       -> Constants::workgroup_size
#   layout(constant_id = N) const uint|int|float|bool NAME = DEFAULT;  -> Constants::NAME
#   layout(push_constant) uniform ... { uvec2 a, b; uint n; float eps; } p;  -> Push
# and writes, per family, a Constants struct (specialization constants by name, in
# constant-id order) and a Push struct laid out exactly as the shader's block (device
# addresses as shaders::Address slots, which must come first), both checked at compile
# time against the 128-byte push-constant limit. A device address is a uvec2 member
# (GL_EXT_buffer_reference_uvec2); a uint64_t member is refused, since it would give
# every variant the Int64 capability, which devices without shaderInt64 lack.
# Everything is read at configure time: editing a shader or an include re-runs the
# configure step.
find_program(GLSLANG_VALIDATOR glslangValidator REQUIRED)
include("${CMAKE_CURRENT_LIST_DIR}/KhrShaderCompiler.cmake")

# The lines of a file as a CMake list, with ';', '[' and ']' (which CMake lists treat
# specially) replaced by placeholders.
function(_shader_lines path out)
  file(READ "${path}" text)
  string(REPLACE ";" "<SEMI>" text "${text}")
  string(REPLACE "[" "<LB>" text "${text}")
  string(REPLACE "]" "<RB>" text "${text}")
  string(REPLACE "\n" ";" lines "${text}")
  set(${out} "${lines}" PARENT_SCOPE)
endfunction()

# The lines of a shader with its `#include "x.glsl"` files (from include_dir) expanded in place.
function(_shader_expanded path include_dir out)
  _shader_lines("${path}" lines)
  set(result "")
  foreach(line IN LISTS lines)
    if(line MATCHES "^#include \"([^\"]+)\"")
      # Markers around an include tell the reader which file a declaration came from.
      get_filename_component(include_stem "${CMAKE_MATCH_1}" NAME_WE)
      _shader_expanded("${include_dir}/${CMAKE_MATCH_1}" "${include_dir}" inner)
      list(APPEND result "<BEGIN ${include_stem}>" ${inner} "<END>")
    else()
      list(APPEND result "${line}")
    endif()
  endforeach()
  set(${out} "${result}" PARENT_SCOPE)
endfunction()

function(_glsl_to_cpp_type glsl out)
  if(glsl STREQUAL "uint" OR glsl STREQUAL "bool")
    set(${out} "uint32_t" PARENT_SCOPE)  # VkBool32 for bool
  elseif(glsl STREQUAL "int")
    set(${out} "int32_t" PARENT_SCOPE)
  elseif(glsl STREQUAL "float")
    set(${out} "float" PARENT_SCOPE)
  else()
    message(FATAL_ERROR "shader interface: unsupported GLSL type '${glsl}'")
  endif()
endfunction()

# Writes into ${out} the C++ declarations of one shader family (see the header above).
function(_shader_interface src include_dir stem first_id axes out)
  _shader_expanded("${src}" "${include_dir}" lines)
  set(constants "")  # entries "<id>|<type>|<name>|<default>"
  set(push "")       # C++ member declarations
  set(addresses 0)
  set(scalars 0)
  set(in_push FALSE)
  set(files "${stem}")  # the include stack
  set(push_file "${stem}")
  foreach(line IN LISTS lines)
    string(REGEX REPLACE "//.*$" "" code "${line}")
    if(line MATCHES "^<BEGIN (.+)>$")
      list(PREPEND files "${CMAKE_MATCH_1}")
    elseif(line STREQUAL "<END>")
      list(POP_FRONT files)
    elseif(in_push)
      if(code MATCHES "^}")
        set(in_push FALSE)
      elseif(code MATCHES "^ *(uvec2|uint64_t|uint|int|float) +([A-Za-z0-9_, ]+)<SEMI>")
        set(type "${CMAKE_MATCH_1}")
        string(REPLACE " " "" names "${CMAKE_MATCH_2}")
        string(REPLACE "," ";" name_list "${names}")
        list(LENGTH name_list n)
        if(type STREQUAL "uint64_t")
          message(FATAL_ERROR "${src}: push-constant member '${names}' is uint64_t: declare device addresses as "
                              "uvec2 (GL_EXT_buffer_reference_uvec2), which needs no shaderInt64")
        endif()
        if(type STREQUAL "uvec2")
          if(scalars GREATER 0)
            message(FATAL_ERROR "${src}: push-constant addresses must come before the scalars")
          endif()
          math(EXPR addresses "${addresses} + ${n}")
          string(REPLACE "," ", " shown "${names}")
          string(APPEND push "    Address ${shown};\n")
        else()
          math(EXPR scalars "${scalars} + ${n}")
          _glsl_to_cpp_type("${type}" cpp)
          string(REPLACE "," ", " shown "${names}")
          string(APPEND push "    ${cpp} ${shown};\n")
        endif()
      elseif(NOT code MATCHES "^ *$")
        message(FATAL_ERROR "${src}: cannot read push-constant member '${line}'")
      endif()
    elseif(code MATCHES "layout\\(push_constant\\)")
      set(in_push TRUE)
      list(GET files 0 push_file)
    elseif(code MATCHES "layout\\(local_size_x_id = 0\\) in")
      list(APPEND constants "0|uint|workgroup_size|1")
    elseif(code MATCHES "layout\\(constant_id = ([0-9]+)\\) const (uint|int|float|bool) ([A-Za-z0-9_]+) = ([^<]+)<SEMI>")
      string(STRIP "${CMAKE_MATCH_4}" default)
      list(APPEND constants "${CMAKE_MATCH_1}|${CMAKE_MATCH_2}|${CMAKE_MATCH_3}|${default}")
    endif()
  endforeach()

  # Constants in constant-id order (designated initializers follow declaration order).
  set(keyed "")
  foreach(c IN LISTS constants)
    string(REPLACE "|" ";" parts "${c}")
    list(GET parts 0 id)
    string(LENGTH "${id}" len)
    if(len EQUAL 1)
      set(id "0${id}")
    endif()
    list(APPEND keyed "${id}|${c}")
  endforeach()
  list(SORT keyed)
  set(fields "")
  set(ids "")
  foreach(c IN LISTS keyed)
    string(REPLACE "|" ";" parts "${c}")
    list(GET parts 1 id)
    list(GET parts 2 type)
    list(GET parts 3 name)
    list(GET parts 4 default)
    if(type STREQUAL "bool")
      if(default STREQUAL "true")
        set(default 1)
      else()
        set(default 0)
      endif()
    endif()
    _glsl_to_cpp_type("${type}" cpp)
    if(cpp STREQUAL "float" AND NOT default MATCHES "[.eE]")
      set(default "${default}.0")
    endif()
    if(cpp STREQUAL "float")
      set(default "${default}f")
    endif()
    string(APPEND fields "    ${cpp} ${name} = ${default};\n")
    list(APPEND ids "${id}")
  endforeach()
  list(JOIN ids ", " id_list)
  list(LENGTH ids n_constants)
  if(n_constants EQUAL 0)
    set(id_list "0")  # C++ has no empty arrays; kConstantCount says how many are real
  endif()

  # Variant selector: the offset from the family's first id in mixed radix, axis i its
  # digit (0: none of its alternatives, j: the j-th), the first axis the lowest digit.
  set(variant_fields "")
  set(offset "")
  set(conflicts "")
  set(stride 1)
  foreach(axis IN LISTS axes)
    string(REPLACE "|" ";" alternatives "${axis}")
    set(digit 1)
    set(names "")
    foreach(alt IN LISTS alternatives)
      string(APPEND variant_fields " bool ${alt} = false;")
      math(EXPR value "${digit} * ${stride}")
      string(APPEND offset " + (v.${alt} ? ${value}u : 0u)")
      list(APPEND names "v.${alt}")
      math(EXPR digit "${digit} + 1")
    endforeach()
    list(LENGTH alternatives n_alternatives)
    if(n_alternatives GREATER 1)
      list(JOIN names " + " sum)
      string(APPEND conflicts "    if (int(${sum}) > 1) throw std::logic_error(\"${stem}: one of ${axis} at most\");\n")
    endif()
    math(EXPR stride "${stride} * ${digit}")
  endforeach()
  # (Declared outside the family struct: a nested struct's member defaults are not
  # usable in a default argument of the enclosing class.)
  set(variant_struct "struct ${stem}_variant {${variant_fields} };\n")
  if(variant_fields STREQUAL "")
    set(variant_body "  using Variant = ${stem}_variant;\n  static constexpr ShaderId id(Variant = {}) { return ShaderId(${first_id}u); }\n")
  else()
    set(variant_body "  using Variant = ${stem}_variant;\n  static constexpr ShaderId id(Variant v = {}) {\n${conflicts}    return ShaderId(${first_id}u${offset});\n  }\n")
  endif()
  # A push block from an include is one struct shared by every family including it.
  set(push_struct "struct ${push_file}_push {\n  static constexpr uint32_t kAddressSlots = ${addresses};\n${push}};\n")
  string(APPEND push_struct "static_assert(sizeof(${push_file}_push) <= kPushConstantBytes, \"${push_file}: push constants over 128 bytes\");\n")
  string(APPEND push_struct "static_assert(sizeof(${push_file}_push) == ${addresses} * 8 + ${scalars} * 4, \"${push_file}: push layout\");\n\n")
  string(REPLACE "\n    " "\n  " push_struct "${push_struct}")
  get_property(emitted GLOBAL PROPERTY LONGSTREAM_EMITTED_PUSH_STRUCTS)
  set(text "")
  if(NOT push_file IN_LIST emitted)
    set_property(GLOBAL APPEND PROPERTY LONGSTREAM_EMITTED_PUSH_STRUCTS "${push_file}")
    set(text "${push_struct}")
  endif()
  string(APPEND text "${variant_struct}struct ${stem} {\n${variant_body}")
  string(APPEND text "  struct Constants {\n${fields}  };\n")
  string(APPEND text "  static constexpr uint32_t kConstantIds[] = {${id_list}};\n")
  string(APPEND text "  static constexpr uint32_t kConstantCount = ${n_constants};\n")
  string(APPEND text "  using Push = ${push_file}_push;\n")
  string(APPEND text "};\n\n")
  set(${out} "${text}" PARENT_SCOPE)
  set(${out}_constant_ids "${id_list}" PARENT_SCOPE)
  set(${out}_constant_count "${n_constants}" PARENT_SCOPE)
  math(EXPR push_bytes "${addresses} * 8 + ${scalars} * 4")
  set(${out}_push_bytes "${push_bytes}" PARENT_SCOPE)
endfunction()

function(longstream_embed_shaders target shader_dir)
  file(GLOB shader_sources CONFIGURE_DEPENDS "${shader_dir}/*.comp")
  file(GLOB shader_includes CONFIGURE_DEPENDS "${shader_dir}/include/*.glsl")
  set(gen_dir "${CMAKE_CURRENT_BINARY_DIR}/spirv")
  set(header_dir "${CMAKE_CURRENT_BINARY_DIR}/generated")
  file(MAKE_DIRECTORY "${gen_dir}" "${header_dir}/shaders")
  set(generated_sources "")
  set(table_entries "")
  set(extern_decls "")
  set(enum_entries "")
  set(families "")
  set(next_id 0)
  set_property(GLOBAL PROPERTY LONGSTREAM_EMITTED_PUSH_STRUCTS "")
  set_property(GLOBAL PROPERTY LONGSTREAM_KHR_COOPMAT_MODULES "")
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${shader_sources} ${shader_includes})
  foreach(src IN LISTS shader_sources)
    get_filename_component(stem "${src}" NAME_WE)
    # Axes: "suffix=DEFINE[|suffix=DEFINE...]" items from the one `// variants:` line, as
    # "a|b" (suffixes) and "A|B" (defines) per axis.
    set(axes "")
    set(axis_defines "")
    file(STRINGS "${src}" variant_lines REGEX "^// variants?: ")
    list(LENGTH variant_lines n_lines)
    if(n_lines GREATER 1)
      message(FATAL_ERROR "${src}: one '// variants:' line per shader")
    endif()
    if(n_lines EQUAL 1)
      string(REGEX REPLACE "^// variants: +" "" spec "${variant_lines}")
      if(spec STREQUAL variant_lines)
        message(FATAL_ERROR "${src}: write '// variants: suffix=DEFINE ...'")
      endif()
      string(REGEX REPLACE " +" ";" pairs "${spec}")
      foreach(item IN LISTS pairs)
        string(REPLACE "|" ";" alternatives "${item}")
        set(suffixes "")
        set(defines "")
        foreach(pair IN LISTS alternatives)
          if(NOT pair MATCHES "^([a-z0-9]+)=([A-Z0-9_]+)$")
            message(FATAL_ERROR "${src}: variant '${pair}' is not suffix=DEFINE")
          endif()
          list(APPEND suffixes "${CMAKE_MATCH_1}")
          list(APPEND defines "${CMAKE_MATCH_2}")
        endforeach()
        list(JOIN suffixes "|" suffixes)
        list(JOIN defines "|" defines)
        list(APPEND axes "${suffixes}")
        list(APPEND axis_defines "${defines}")
      endforeach()
    endif()
    _shader_interface("${src}" "${shader_dir}/include" "${stem}" "${next_id}" "${axes}" family)
    string(APPEND families "${family}")

    list(LENGTH axes n_axes)
    set(n_variants 1)
    foreach(axis IN LISTS axes)
      string(REPLACE "|" ";" alternatives "${axis}")
      list(LENGTH alternatives n_alternatives)
      math(EXPR n_variants "${n_variants} * (${n_alternatives} + 1)")
    endforeach()
    math(EXPR last_variant "${n_variants} - 1")
    foreach(index RANGE 0 ${last_variant})
      set(name "${stem}")
      set(define_flags "")
      set(rest ${index})
      if(n_axes GREATER 0)
        math(EXPR last_axis "${n_axes} - 1")
        foreach(i RANGE 0 ${last_axis})
          list(GET axes ${i} suffixes)
          list(GET axis_defines ${i} defines)
          string(REPLACE "|" ";" suffixes "${suffixes}")
          string(REPLACE "|" ";" defines "${defines}")
          list(LENGTH suffixes n_alternatives)
          math(EXPR radix "${n_alternatives} + 1")
          math(EXPR digit "${rest} % ${radix}")
          math(EXPR rest "${rest} / ${radix}")
          if(digit GREATER 0)
            math(EXPR at "${digit} - 1")
            list(GET suffixes ${at} suffix)
            list(GET defines ${at} define)
            string(APPEND name "_${suffix}")
            list(APPEND define_flags "-D${define}=1")
          endif()
        endforeach()
      endif()
      set(spv "${gen_dir}/${name}.spv")
      set(cpp "${gen_dir}/${name}.spv.cpp")
      set(compiler "${GLSLANG_VALIDATOR}")
      if("-DCOOPMAT_KHR=1" IN_LIST define_flags)
        set(compiler "${LONGSTREAM_KHR_COMPILER}")
        set_property(GLOBAL APPEND PROPERTY LONGSTREAM_KHR_COOPMAT_MODULES "${name}")
      endif()
      if(compiler)
        add_custom_command(
          OUTPUT "${cpp}"
          COMMAND "${compiler}" -V --target-env vulkan1.3 -I${shader_dir}/include
                  ${define_flags} -o "${spv}" "${src}"
          COMMAND "${CMAKE_COMMAND}" -DSPV=${spv} -DCPP=${cpp} -DNAME=${name}
                  -P "${PROJECT_SOURCE_DIR}/cmake/SpvToCpp.cmake"
          DEPENDS "${src}" ${shader_includes} "${PROJECT_SOURCE_DIR}/cmake/SpvToCpp.cmake"
          COMMENT "GLSL -> SPIR-V ${name}"
          VERBATIM)
      else()
        # Left out (no KHR compiler): an empty module, so every ShaderId stays the same.
        file(CONFIGURE OUTPUT "${cpp}" CONTENT "#include <cstddef>\n#include <cstdint>\nnamespace longstream::shaders {\n\
extern const uint32_t spv_${name}[];\nextern const size_t spv_${name}_words;\n\
const uint32_t spv_${name}[] = {0u};\nconst size_t spv_${name}_words = 0;\n}\n")
        file(REMOVE "${spv}")
      endif()
      list(APPEND generated_sources "${cpp}")
      string(APPEND extern_decls "extern const uint32_t spv_${name}[];\nextern const size_t spv_${name}_words;\n")
      string(APPEND table_entries
             "    {\"${name}\", spv_${name}, spv_${name}_words, ${stem}::kConstantIds, ${stem}::kConstantCount, ${family_push_bytes}},\n")
      string(APPEND enum_entries "  ${name} = ${next_id},\n")
      math(EXPR next_id "${next_id} + 1")
    endforeach()
  endforeach()

  if(LONGSTREAM_KHR_COMPILER)
    set(khr_built true)
  else()
    set(khr_built false)
  endif()
  set(header "${header_dir}/shaders/shader_interface.hpp")
  file(CONFIGURE OUTPUT "${header}.in" CONTENT
"// Generated by cmake/EmbedShaders.cmake from shaders/*.comp: do not edit.
// Every embedded SPIR-V module as a ShaderId; per shader family its variant selector,
// its specialization constants by name and its push-constant block.
#pragma once
#include <cstdint>
#include <stdexcept>

#include \"runtime/shader_table.hpp\"

namespace longstream::shaders {

enum class ShaderId : uint32_t {
@enum_entries@};
inline constexpr uint32_t kShaderCount = @next_id@;
// Whether the KHR cooperative-matrix variants were compiled (a glslang >= 13 was configured);
// without it their table entries have no words.
inline constexpr bool kKhrModulesBuilt = @khr_built@;

@families@}  // namespace longstream::shaders
" @ONLY)
  file(COPY_FILE "${header}.in" "${header}" ONLY_IF_DIFFERENT)

  set(table_cpp "${gen_dir}/shader_table.cpp")
  file(CONFIGURE OUTPUT "${table_cpp}.in" CONTENT
"// Generated by cmake/EmbedShaders.cmake: every embedded SPIR-V module, indexed by ShaderId.
#include <cstddef>
#include <cstdint>
#include \"shaders/shader_interface.hpp\"
namespace longstream::shaders {
@extern_decls@
const ShaderBlob kShaderTable[] = {
@table_entries@};
const size_t kShaderTableSize = sizeof(kShaderTable) / sizeof(kShaderTable[0]);
static_assert(sizeof(kShaderTable) / sizeof(kShaderTable[0]) == kShaderCount);
}  // namespace longstream::shaders
" @ONLY)
  file(COPY_FILE "${table_cpp}.in" "${table_cpp}" ONLY_IF_DIFFERENT)
  add_library(${target} STATIC ${generated_sources} "${table_cpp}")
  target_include_directories(${target} PUBLIC "${PROJECT_SOURCE_DIR}" "${header_dir}")
endfunction()
