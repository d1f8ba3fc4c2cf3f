# check_amalgamation.cmake -- fails unless the single-file drop-in SOURCE (the generated
# mrcrash.c), compiled on its own to an object with `CC -std=c99 -pedantic -c`, defines as global
# symbols exactly the functions that HEADER declares with MRC_API. A host compiles mrcrash.c into
# its own program, where no version script or visibility attribute hides anything: an internal
# mrc__* name (or any other helper) left with external linkage would clash with the host's names
# and become part of what the host exports. Globals are the symbols `NM` lists with an upper-case
# type (T, D, B, R, C, ...) other than U (undefined, e.g. libm's functions).
#   cmake -DHEADER=include/mrcrash.h -DSOURCE=build/amalgamation/mrcrash.c -DCC=cc -DNM=nm
#         -DWORK_DIR=<scratch directory> -P check_amalgamation.cmake
cmake_minimum_required(VERSION 3.16)
foreach(v HEADER SOURCE CC NM WORK_DIR)
  if(NOT ${v})
    message(FATAL_ERROR "check_amalgamation.cmake: -D${v}=... is required")
  endif()
endforeach()

include("${CMAKE_CURRENT_LIST_DIR}/header_functions.cmake")
mrc_header_functions("${HEADER}" declared)

file(MAKE_DIRECTORY "${WORK_DIR}")
set(object "${WORK_DIR}/mrcrash_amalgamation.o")
file(REMOVE "${object}")
execute_process(COMMAND "${CC}" -std=c99 -pedantic -c "${SOURCE}" -o "${object}"
  RESULT_VARIABLE rc ERROR_VARIABLE cc_err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "${CC} -std=c99 -pedantic -c ${SOURCE} failed (${rc}):\n${cc_err}")
endif()
execute_process(COMMAND "${NM}" "${object}" OUTPUT_VARIABLE nm_out RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "${NM} ${object} failed (${rc})")
endif()

string(REPLACE "\n" ";" nm_lines "${nm_out}")
set(globals "")
foreach(line IN LISTS nm_lines)
  if(line MATCHES "^[0-9a-fA-F]* *([A-Z]) ([^ ]+)$" AND NOT CMAKE_MATCH_1 STREQUAL "U")
    list(APPEND globals "${CMAKE_MATCH_2}")
  endif()
endforeach()
list(REMOVE_DUPLICATES globals)
list(SORT globals)

set(internal "")
set(other "")
foreach(name IN LISTS globals)
  list(FIND declared "${name}" at)
  if(name MATCHES "^mrc__")
    list(APPEND internal "${name}")
  elseif(at EQUAL -1)
    list(APPEND other "${name}")
  endif()
endforeach()
set(missing ${declared})
if(globals)
  list(REMOVE_ITEM missing ${globals})
endif()
list(LENGTH declared n_declared)
list(LENGTH globals n_globals)
if(internal OR other OR missing)
  foreach(v internal other missing)
    string(REPLACE ";" " " ${v} "${${v}}")
  endforeach()
  message(FATAL_ERROR "${SOURCE} does not define exactly the header's functions as globals "
    "(${n_declared} declared, ${n_globals} global)\n"
    "  internal mrc__ names with external linkage: ${internal}\n"
    "  other globals not declared by the header: ${other}\n"
    "  declared by the header but not defined: ${missing}")
endif()
message(STATUS "${n_globals} global symbols in the drop-in object, exactly the ${n_declared} functions declared with MRC_API")
