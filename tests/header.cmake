# Header hygiene: include/mrcrash.h compiles on its own, included twice (its guard), as C99, C11,
# C++11 and C++17 with every usual warning an error. Each check is a ctest test that runs the
# compiler on a one-line translation unit. The C++ compiler is looked for, and the CXX language
# enabled, for these tests only; without one the C++ checks are reported as not registered.
if(NOT CMAKE_CXX_COMPILER_LOADED)
  include(CheckLanguage)
  check_language(CXX)
  if(CMAKE_CXX_COMPILER)
    enable_language(CXX)
  endif()
endif()

set(_mrc_tu "${CMAKE_CURRENT_BINARY_DIR}/header_alone.c")
file(WRITE "${_mrc_tu}" "/* mrcrash.h alone, twice: it must include what it needs and be guarded */
#include \"mrcrash.h\"
#include \"mrcrash.h\"
")
set(_mrc_strict -Wall -Wextra -Wpedantic -Werror -Wconversion -Wshadow -Wundef)

if(CMAKE_C_COMPILER_ID MATCHES "GNU|Clang")
  foreach(std c99 c11)
    add_test(NAME header_${std} COMMAND ${CMAKE_C_COMPILER} -std=${std} ${_mrc_strict} -fsyntax-only
      -I "${PROJECT_SOURCE_DIR}/include" "${_mrc_tu}")
  endforeach()
else()
  message(STATUS "header tests: C compiler ${CMAKE_C_COMPILER_ID} not driven; not registered")
endif()

if(CMAKE_CXX_COMPILER AND CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  foreach(std c++11 c++17)
    string(REPLACE "+" "x" _name "${std}")
    add_test(NAME header_${_name} COMMAND ${CMAKE_CXX_COMPILER} -x c++ -std=${std} ${_mrc_strict}
      -Wold-style-cast -Wzero-as-null-pointer-constant -fsyntax-only
      -I "${PROJECT_SOURCE_DIR}/include" "${_mrc_tu}")
  endforeach()
else()
  message(WARNING "header tests: no GNU or Clang C++ compiler (install g++); C++11/C++17 checks not registered")
endif()
