# amalgamate.cmake -- writes the single-file drop-in of mrcrash: MRC_OUTPUT_DIR/mrcrash.c, every
# src/*.c in name order with each private header (src/*.h) inlined at its first inclusion only
# (its include guard kept), and MRC_OUTPUT_DIR/mrcrash.h, a copy of the public header that the
# generated file includes once at its top. System headers stay #include <...> lines. The result is
# one translation unit, so file-scope static names of different sources must not collide, and the
# internal mrc__* names, external in the library build, are made static here so that the file
# exports the public mrc_* functions only; the amalgamation tests compile it with -std=c99
# -pedantic and check both.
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

# Gives internal linkage to the library's internal names in the text held by text_var. In the
# library build they stay external (several objects share them) and the version script hides
# them; in the single file nothing would, so a host compiling it would export them and could clash
# with them. Every file-scope declaration or definition of a name starting with mrc__ (a function,
# whatever its return type, or data: arrays, scalars, `extern const` declarations) that begins at
# the start of a line is given the storage class MRC__INTERNAL (static; an `extern` is dropped).
# Declarations are found by their shape, not from a list of names, so a new internal function
# needs nothing here. The text is worked on line by line with ; [ ] encoded (CMake lists would
# split or group on them). A declaration this reading misses keeps external linkage and fails
# the amalgamation_linkage test.
function(mrc_internal_linkage text_var)
  string(ASCII 1 sc)
  string(ASCII 2 lb)
  string(ASCII 3 rb)
  set(text "\n${${text_var}}")
  string(REPLACE ";" "${sc}" text "${text}")
  string(REPLACE "[" "${lb}" text "${text}")
  string(REPLACE "]" "${rb}" text "${text}")
  set(id "[A-Za-z_][A-Za-z0-9_]*")
  # declaration specifiers and pointer declarators before the name: `int `, `mrc_ode *`,
  # `extern const double `, `int (*` (a function returning a pointer to function)
  set(specifiers "[A-Za-z0-9_ \t*]*[ \t*](\\([ \t]*\\*[ \t*]*)*")
  # a line at column 0 starting with an identifier (indented lines are inside a body, a struct, an
  # initializer or a continuation; comments, preprocessor lines and braces start otherwise)
  string(REGEX MATCHALL "\n${id}[^\n]*" lines "${text}")
  list(REMOVE_DUPLICATES lines)
  foreach(line IN LISTS lines)
    string(SUBSTRING "${line}" 1 -1 body)
    if(body MATCHES "^(static|typedef|MRC__INTERNAL)[^A-Za-z0-9_]")
      continue()
    endif()
    # the head: the line up to the first { = or ; (the specifiers and the declarator's name)
    string(REGEX MATCH "^[^{=${sc}]*" head "${body}")
    string(LENGTH "${head}" head_len)
    string(SUBSTRING "${body}" ${head_len} 1 stop)
    set(internal FALSE)
    if(head MATCHES "^${specifiers}mrc__[A-Za-z0-9_]*[ \t]*[(${lb}]")
      set(internal TRUE) # a function, or an array
    elseif((stop STREQUAL "=" OR stop STREQUAL "${sc}") AND head MATCHES "^${specifiers}mrc__[A-Za-z0-9_]*[ \t]*$"
           AND NOT head MATCHES "^(struct|union|enum)[ \t]+${id}[ \t]*$")
      set(internal TRUE) # a scalar object (not a tag's forward declaration)
    endif()
    if(internal)
      string(REGEX REPLACE "^extern[ \t]+" "" body "${body}")
      string(REPLACE "${line}" "\nMRC__INTERNAL ${body}" text "${text}")
    endif()
  endforeach()
  # the return type alone on the line before the name (`int\nmrc__f(void)`)
  string(REGEX MATCHALL "\n[A-Za-z_][A-Za-z0-9_ \t*]*\n[ \t*]*mrc__[A-Za-z0-9_]*[ \t]*\\(" split "${text}")
  list(REMOVE_DUPLICATES split)
  foreach(decl IN LISTS split)
    string(SUBSTRING "${decl}" 1 -1 body)
    if(NOT body MATCHES "^(static|typedef|MRC__INTERNAL)[^A-Za-z0-9_]")
      string(REGEX REPLACE "^extern[ \t]+" "" body "${body}")
      string(REPLACE "${decl}" "\nMRC__INTERNAL ${body}" text "${text}")
    endif()
  endforeach()
  string(REPLACE "${sc}" ";" text "${text}")
  string(REPLACE "${lb}" "[" text "${text}")
  string(REPLACE "${rb}" "]" text "${text}")
  string(SUBSTRING "${text}" 1 -1 text)
  set(${text_var} "${text}" PARENT_SCOPE)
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
# What the generator writes in place of the library's external linkage for its internal names.
# Static, and marked possibly unused: the library build does not diagnose an internal function no
# source calls, and the drop-in must not add that warning to a host's build.
string(APPEND amalgamation "
#if defined(__GNUC__)
#define MRC__INTERNAL static __attribute__((unused))
#else
#define MRC__INTERNAL static
#endif
")
foreach(src IN LISTS sources)
  mrc_resolve("${MRC_SRC}/${src}" body)
  string(APPEND amalgamation "\n/* ==== src/${src} ==== */\n${body}")
endforeach()

mrc_internal_linkage(amalgamation)

file(MAKE_DIRECTORY "${MRC_OUTPUT_DIR}")
file(WRITE "${MRC_OUTPUT_DIR}/mrcrash.c" "${amalgamation}")
configure_file("${MRC_PUBLIC_HEADER}" "${MRC_OUTPUT_DIR}/mrcrash.h" COPYONLY)
