# check_exports.cmake -- fails unless the shared library LIBRARY exports exactly the functions that
# HEADER declares with MRC_API (read by header_functions.cmake); exports are the defined dynamic
# symbols that `NM -D --defined-only` lists, with symbol versions stripped and the version-node
# symbols (type A) left out.
#   cmake -DHEADER=include/mrcrash.h -DLIBRARY=libmrcrash.so -DNM=nm -P check_exports.cmake
cmake_minimum_required(VERSION 3.16)
foreach(v HEADER LIBRARY NM)
  if(NOT ${v})
    message(FATAL_ERROR "check_exports.cmake: -D${v}=... is required")
  endif()
endforeach()

include("${CMAKE_CURRENT_LIST_DIR}/header_functions.cmake")
mrc_header_functions("${HEADER}" declared)

execute_process(COMMAND "${NM}" -D --defined-only "${LIBRARY}" OUTPUT_VARIABLE nm_out RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "${NM} -D --defined-only ${LIBRARY} failed (${rc})")
endif()
string(REPLACE "\n" ";" nm_lines "${nm_out}")
set(exported "")
foreach(line IN LISTS nm_lines)
  if(line MATCHES "^[0-9a-fA-F]* *([A-Za-z]) ([^ @]+)")
    set(type "${CMAKE_MATCH_1}")
    set(name "${CMAKE_MATCH_2}")
    if(NOT type STREQUAL "A") # A: the version node (MRCRASH_1), not a symbol of the interface
      list(APPEND exported "${name}")
    endif()
  endif()
endforeach()
list(REMOVE_DUPLICATES exported)
list(SORT exported)

set(missing ${declared})
if(exported)
  list(REMOVE_ITEM missing ${exported})
endif()
set(extra ${exported})
list(REMOVE_ITEM extra ${declared})
list(LENGTH declared n_declared)
list(LENGTH exported n_exported)
if(missing OR extra)
  string(REPLACE ";" " " missing "${missing}")
  string(REPLACE ";" " " extra "${extra}")
  message(FATAL_ERROR "${LIBRARY} does not export exactly the header's functions "
    "(${n_declared} declared, ${n_exported} exported)\n"
    "  declared but not exported: ${missing}\n  exported but not declared: ${extra}")
endif()
message(STATUS "${n_exported} exported symbols, exactly the ${n_declared} functions declared with MRC_API")
