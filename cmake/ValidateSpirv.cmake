# ctest script: runs spirv-val on every embedded SPIR-V module of the build and fails on
# the first invalid one. Lavapipe and SwiftShader never load the cooperative-matrix
# (GL_NV_cooperative_matrix) variants, so this is the check they get without a GPU; the
# script also fails when it finds none of them (a build that lost them would pass vacuously).
#   cmake -DSPIRV_VAL=/usr/bin/spirv-val -DSPIRV_DIR=build/shaders/spirv -P ValidateSpirv.cmake
file(GLOB modules "${SPIRV_DIR}/*.spv")
list(LENGTH modules count)
if(count EQUAL 0)
  message(FATAL_ERROR "no SPIR-V modules in ${SPIRV_DIR}")
endif()
set(cooperative "")
foreach(spv IN LISTS modules)
  execute_process(COMMAND "${SPIRV_VAL}" --target-env vulkan1.3 "${spv}" RESULT_VARIABLE rc OUTPUT_VARIABLE out
                  ERROR_VARIABLE out)
  get_filename_component(name "${spv}" NAME_WE)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "spirv-val rejects ${name}: ${out}")
  endif()
  # The extension's name is a literal string in the module (OpExtension).
  file(STRINGS "${spv}" nv REGEX "SPV_NV_cooperative_matrix")
  if(nv)
    list(APPEND cooperative "${name}")
  endif()
endforeach()
if(NOT cooperative)
  message(FATAL_ERROR "no module uses SPV_NV_cooperative_matrix: the real cooperative-matrix variants are missing")
endif()
list(LENGTH cooperative n_cooperative)
list(JOIN cooperative ", " shown)
message(STATUS "spirv-val: ${count} modules valid, ${n_cooperative} on NV cooperative matrices (${shown})")
