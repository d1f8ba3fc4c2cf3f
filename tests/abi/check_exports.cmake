# check_exports.cmake -- fails unless the shared library LIBRARY exports exactly the functions that
# HEADER declares with MRC_API. Declarations are read from the header text with comments and
# preprocessor lines removed (so the definitions of MRC_API itself and any mention in prose are
# not taken for declarations); exports are the defined dynamic symbols that `NM -D --defined-only`
# lists, with symbol versions stripped and the version-node symbols (type A) left out.
#   cmake -DHEADER=include/mrcrash.h -DLIBRARY=libmrcrash.so -DNM=nm -P check_exports.cmake
cmake_minimum_required(VERSION 3.16)
foreach(v HEADER LIBRARY NM)
  if(NOT ${v})
    message(FATAL_ERROR "check_exports.cmake: -D${v}=... is required")
  endif()
endforeach()

file(READ "${HEADER}" text)
# Block comments, then line comments, then preprocessor lines with their continuations. A
# semicolon is replaced first because CMake would otherwise split the text into a list.
string(REPLACE ";" "<semicolon>" text "${text}")
string(REGEX REPLACE "/\\*([^*]|\\*+[^*/])*\\*+/" " " text "${text}")
string(REGEX REPLACE "//[^\n]*" "" text "${text}")
string(REGEX REPLACE "\\\\\n" " " text "${text}")
string(REGEX REPLACE "(^|\n)[ \t]*#[^\n]*" "\\1" text "${text}")

# MRC_API <return type and qualifiers> name(   -- the name is the last identifier before "(".
string(REGEX MATCHALL "MRC_API[^(<]*\\(" decls "${text}")
set(declared "")
foreach(d IN LISTS decls)
  string(REGEX MATCH "([A-Za-z_][A-Za-z0-9_]*)[ \t\n]*\\($" _m "${d}")
  list(APPEND declared "${CMAKE_MATCH_1}")
endforeach()
string(REGEX MATCHALL "MRC_API" _uses "${text}")
list(LENGTH _uses n_uses)
list(LENGTH declared n_declared)
if(NOT n_uses EQUAL n_declared OR n_declared EQUAL 0)
  message(FATAL_ERROR "read ${n_declared} declarations from ${n_uses} uses of MRC_API in ${HEADER}")
endif()
list(REMOVE_DUPLICATES declared)
list(SORT declared)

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
