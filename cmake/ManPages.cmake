# Writes the man pages into OUT_DIR with Debian's help2man, from the programs' --help:
# longstream(1), one longstream-COMMAND(1) per command (`longstream completion commands`
# lists them with their summaries) and longstream-bench(1), each gzipped. Run by the build
# (cmake/Packaging.cmake):
#   cmake -DHELP2MAN=... -DGZIP=... -DLONGSTREAM=... -DBENCH=... -DVERSION=... -DOUT_DIR=... -P ManPages.cmake
include("${CMAKE_CURRENT_LIST_DIR}/CommandOutput.cmake")

file(REMOVE_RECURSE "${OUT_DIR}")
file(MAKE_DIRECTORY "${OUT_DIR}")
set(source "longstream-vk ${VERSION}")

# man_page(NAME SUMMARY SEE_ALSO PROGRAM...): NAME.1.gz for the program (a command line:
# help2man runs "PROGRAM --help"), its version VERSION and the SEE ALSO paragraph given.
function(man_page name summary see_also)
  set(include_file "${OUT_DIR}/${name}.include")
  file(WRITE "${include_file}" "[SEE ALSO]\n${see_also}\n")
  list(JOIN ARGN " " program)
  command_output_to_file("${OUT_DIR}/${name}.1" "${HELP2MAN}" --no-info --section=1 "--version-string=${VERSION}"
                         "--name=${summary}" "--source=${source}" "--manual=LongStream" "--include=${include_file}"
                         "${program}")
  # help2man titles a command line's page after its first word: title it NAME, as git-commit(1).
  file(READ "${OUT_DIR}/${name}.1" page)
  string(TOUPPER "${name}" title)
  string(REGEX REPLACE "\n\\.TH [^ ]+ " "\n.TH ${title} " page "${page}")
  string(REGEX REPLACE "\n\\.SH NAME\n[^\n]* \\\\- " "\n.SH NAME\n${name} \\\\- " page "${page}")
  # The help's first line, "usage: ...", as the SYNOPSIS (help2man knows only "Usage:").
  string(REGEX REPLACE "\n\\.SH DESCRIPTION\nusage: ([^\n]*)\n\\.PP\n" "\n.SH SYNOPSIS\n\\1\n.SH DESCRIPTION\n"
         page "${page}")
  file(WRITE "${OUT_DIR}/${name}.1" "${page}")
  file(REMOVE "${include_file}")
  execute_process(COMMAND "${GZIP}" -9nf "${OUT_DIR}/${name}.1" RESULT_VARIABLE gzip_failed)
  if(gzip_failed)
    message(FATAL_ERROR "gzip ${OUT_DIR}/${name}.1 failed")
  endif()
endfunction()

execute_process(COMMAND "${LONGSTREAM}" completion commands OUTPUT_VARIABLE listing RESULT_VARIABLE failed)
if(failed)
  message(FATAL_ERROR "${LONGSTREAM} completion commands failed")
endif()
string(REPLACE "\n" ";" lines "${listing}")
set(command_pages "")
foreach(line IN LISTS lines)
  if(line MATCHES "^([^\t]+)\t(.*)$")
    set(command "${CMAKE_MATCH_1}")
    man_page("longstream-${command}" "${CMAKE_MATCH_2}" ".BR longstream (1)" "${LONGSTREAM}" "${command}")
    string(APPEND command_pages ".BR longstream-${command} (1),\n")
  endif()
endforeach()
man_page(longstream "streaming 3D reconstruction on Vulkan (LongStream)" "${command_pages}.BR longstream-bench (1)"
         "${LONGSTREAM}")
if(BENCH)
  man_page(longstream-bench "benchmark LongStream inference" ".BR longstream (1)" "${BENCH}")
endif()
