# amalgamate.cmake -- writes the single-file drop-in of mrcrash: MRC_OUTPUT_DIR/mrcrash.c, every
# src/*.c in name order with each private header (src/*.h) inlined at its first inclusion only
# (its include guard kept), and MRC_OUTPUT_DIR/mrcrash.h, a copy of the public header that the
# generated file includes once at its top. System headers stay #include <...> lines. The result is
# one translation unit, so file-scope static names of different sources must not collide; the
# amalgamation test compiles it with -std=c99 -pedantic to keep that true.
#   cmake -DMRC_SOURCE_DIR=<repository> -DMRC_OUTPUT_DIR=<dir> -P cmake/amalgamate.cmake
cmake_minimum_required(VERSION 3.16)
if(NOT MRC_SOURCE_DIR OR NOT MRC_OUTPUT_DIR)
  message(FATAL_ERROR "usage: cmake -DMRC_SOURCE_DIR=<repo> -DMRC_OUTPUT_DIR=<dir> -P amalgamate.cmake")
endif()

set(MRC_SRC "${MRC_SOURCE_DIR}/src")
set(MRC_PUBLIC_HEADER "${MRC_SOURCE_DIR}/include/mrcrash.h")
set(MRC_INLINED "") # private headers already written out

# Returns in out_var the text of `path` with its quoted includes resolved: the public header is
# dropped (included once at the top), a private header is replaced by its own resolved text the
# first time and by a note afterwards, anything else is an error (nothing may escape the drop-in).
# Strings are handled whole, never as lists, because C text is full of semicolons.
function(mrc_resolve path out_var)
  file(READ "${path}" text)
  string(REGEX MATCHALL "#[ \t]*include[ \t]*\"[^\"]+\"" directives "${text}")
  list(REMOVE_DUPLICATES directives)
  foreach(directive IN LISTS directives)
    string(REGEX REPLACE "^#[ \t]*include[ \t]*\"([^\"]+)\"$" "\\1" name "${directive}")
    if(name STREQUAL "mrcrash.h")
      string(REPLACE "${directive}" "/* #include \"mrcrash.h\": included at the top */" text "${text}")
    elseif(EXISTS "${MRC_SRC}/${name}")
      list(FIND MRC_INLINED "${name}" seen)
      if(seen EQUAL -1)
        list(APPEND MRC_INLINED "${name}")
        set(MRC_INLINED "${MRC_INLINED}" PARENT_SCOPE)
        mrc_resolve("${MRC_SRC}/${name}" body)
        set(MRC_INLINED "${MRC_INLINED}" PARENT_SCOPE)
        string(FIND "${text}" "${directive}" at)
        string(LENGTH "${directive}" len)
        string(SUBSTRING "${text}" 0 ${at} head)
        math(EXPR rest_at "${at} + ${len}")
        string(SUBSTRING "${text}" ${rest_at} -1 tail)
        string(REPLACE "${directive}" "/* #include \"${name}\": inlined above */" tail "${tail}")
        set(text "${head}/* ---- begin src/${name} ---- */\n${body}/* ---- end src/${name} ---- */${tail}")
      else()
        string(REPLACE "${directive}" "/* #include \"${name}\": inlined above */" text "${text}")
      endif()
    else()
      message(FATAL_ERROR "${path}: #include \"${name}\" is neither mrcrash.h nor a file in src/")
    endif()
  endforeach()
  set(${out_var} "${text}" PARENT_SCOPE)
endfunction()

file(READ "${MRC_PUBLIC_HEADER}" header)
string(REGEX MATCH "#define MRC_VERSION_MAJOR ([0-9]+)" _m "${header}")
set(major "${CMAKE_MATCH_1}")
string(REGEX MATCH "#define MRC_VERSION_MINOR ([0-9]+)" _m "${header}")
set(minor "${CMAKE_MATCH_1}")
string(REGEX MATCH "#define MRC_VERSION_PATCH ([0-9]+)" _m "${header}")
set(patch "${CMAKE_MATCH_1}")

file(GLOB sources RELATIVE "${MRC_SRC}" "${MRC_SRC}/*.c")
list(SORT sources)
set(amalgamation "/* mrcrash.c -- the whole of mrcrash ${major}.${minor}.${patch} in one C99 source file, to be
 * compiled together with a program that includes mrcrash.h (beside this file):
 *     cc -std=c99 -O2 -c mrcrash.c     then link mrcrash.o and -lm into the program.
 * Generated from the library's src/ directory by cmake/amalgamate.cmake (build target
 * `amalgamation`); do not edit, change the sources instead. Sources, in order:")
foreach(src IN LISTS sources)
  string(APPEND amalgamation " ${src}")
endforeach()
string(APPEND amalgamation " */\n#include \"mrcrash.h\"\n")
foreach(src IN LISTS sources)
  mrc_resolve("${MRC_SRC}/${src}" body)
  string(APPEND amalgamation "\n/* ==== src/${src} ==== */\n${body}")
endforeach()

file(MAKE_DIRECTORY "${MRC_OUTPUT_DIR}")
file(WRITE "${MRC_OUTPUT_DIR}/mrcrash.c" "${amalgamation}")
configure_file("${MRC_PUBLIC_HEADER}" "${MRC_OUTPUT_DIR}/mrcrash.h" COPYONLY)
