# header_functions.cmake -- mrc_header_functions(HEADER OUT_VAR): the sorted names of the functions
# that HEADER declares with MRC_API, shared by the export checks. Declarations are read from the
# header text with comments and preprocessor lines removed (so the definition of MRC_API itself and
# any mention in prose are not taken for declarations); a count that does not match the uses of
# MRC_API is an error, so a declaration the reading misses cannot pass unnoticed.
function(mrc_header_functions header out_var)
  file(READ "${header}" text)
  # A semicolon is replaced first because CMake would otherwise split the text into a list.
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
    message(FATAL_ERROR "read ${n_declared} declarations from ${n_uses} uses of MRC_API in ${header}")
  endif()
  list(REMOVE_DUPLICATES declared)
  list(SORT declared)
  set(${out_var} "${declared}" PARENT_SCOPE)
endfunction()
