# command_output_to_file(FILE COMMAND...): runs COMMAND and writes its standard output to
# FILE whole (FILE.partial, then renamed), failing on a non-zero exit. As a script:
#   cmake -DOUTPUT=FILE -DCOMMAND="exe;arg;..." -P cmake/CommandOutput.cmake
function(command_output_to_file file)
  execute_process(COMMAND ${ARGN} OUTPUT_VARIABLE output ERROR_VARIABLE errors RESULT_VARIABLE result)
  if(NOT result EQUAL 0)
    message(FATAL_ERROR "${ARGN} failed (${result}): ${errors}")
  endif()
  file(WRITE "${file}.partial" "${output}")
  file(RENAME "${file}.partial" "${file}")
endfunction()

if(CMAKE_SCRIPT_MODE_FILE STREQUAL CMAKE_CURRENT_LIST_FILE)
  command_output_to_file("${OUTPUT}" ${COMMAND})
endif()
