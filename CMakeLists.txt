# mrcrash build: a shared library (SOVERSION = ABI major) and a static one from the same pure-C99
# sources, exporting only mrc_* symbols; cmocka tests run by ctest; example programs that
# reproduce the paper's tables; pkg-config and CMake package files; install rules.
cmake_minimum_required(VERSION 3.16)

# One source of truth for the version: the macros in the public header.
file(READ "${CMAKE_CURRENT_SOURCE_DIR}/include/mrcrash.h" _mrc_header)
foreach(_part MAJOR MINOR PATCH)
  string(REGEX MATCH "#define MRC_VERSION_${_part} ([0-9]+)" _m "${_mrc_header}")
  set(_mrc_${_part} "${CMAKE_MATCH_1}")
endforeach()
string(REGEX MATCH "#define MRC_ABI_VERSION ([0-9]+)" _m "${_mrc_header}")
set(MRC_ABI "${CMAKE_MATCH_1}")

project(mrcrash VERSION ${_mrc_MAJOR}.${_mrc_MINOR}.${_mrc_PATCH} LANGUAGES C)

include(GNUInstallDirs)
include(CTest)

option(MRC_WERROR "Treat warnings as errors" OFF)
option(MRC_BUILD_EXAMPLES "Build the example programs" ON)
set(MRC_SANITIZE "" CACHE STRING "Sanitizers for every target, e.g. address,undefined")

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_C_STANDARD 99)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)

set(MRC_WARNINGS "")
if(CMAKE_C_COMPILER_ID MATCHES "GNU|Clang")
  set(MRC_WARNINGS -Wall -Wextra -Wpedantic -Wconversion -Wshadow)
  if(MRC_WERROR)
    list(APPEND MRC_WARNINGS -Werror)
  endif()
endif()
if(MRC_SANITIZE)
  add_compile_options(-fsanitize=${MRC_SANITIZE} -fno-sanitize-recover=all -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=${MRC_SANITIZE})
endif()

file(GLOB MRC_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/src/*.c")
set(MRC_MAP "${CMAKE_CURRENT_SOURCE_DIR}/src/mrcrash.map")

find_library(MRC_LIBM m)

# Shared library: hidden visibility plus a version script, so only mrc_* is exported.
add_library(mrcrash SHARED ${MRC_SOURCES})
target_include_directories(mrcrash PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_definitions(mrcrash PRIVATE MRC_SHARED_BUILD)
target_compile_options(mrcrash PRIVATE ${MRC_WARNINGS})
set_target_properties(mrcrash PROPERTIES
  C_VISIBILITY_PRESET hidden
  VERSION ${PROJECT_VERSION}
  SOVERSION ${MRC_ABI}
  LINK_DEPENDS "${MRC_MAP}")
if(CMAKE_C_COMPILER_ID MATCHES "GNU|Clang" AND NOT APPLE)
  target_link_options(mrcrash PRIVATE "-Wl,--version-script=${MRC_MAP}" "-Wl,--no-undefined")
endif()
if(MRC_LIBM)
  target_link_libraries(mrcrash PRIVATE ${MRC_LIBM})
endif()

add_library(mrcrash_static STATIC ${MRC_SOURCES})
target_include_directories(mrcrash_static PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_options(mrcrash_static PRIVATE ${MRC_WARNINGS})
set_target_properties(mrcrash_static PROPERTIES OUTPUT_NAME mrcrash POSITION_INDEPENDENT_CODE ON)
if(MRC_LIBM)
  target_link_libraries(mrcrash_static PUBLIC ${MRC_LIBM})
endif()

add_library(mrcrash::mrcrash ALIAS mrcrash)
add_library(mrcrash::mrcrash_static ALIAS mrcrash_static)

# pkg-config file, with install directories joined correctly whether absolute or relative.
if(IS_ABSOLUTE "${CMAKE_INSTALL_LIBDIR}")
  set(MRC_PC_LIBDIR "${CMAKE_INSTALL_LIBDIR}")
else()
  set(MRC_PC_LIBDIR "\${exec_prefix}/${CMAKE_INSTALL_LIBDIR}")
endif()
if(IS_ABSOLUTE "${CMAKE_INSTALL_INCLUDEDIR}")
  set(MRC_PC_INCLUDEDIR "${CMAKE_INSTALL_INCLUDEDIR}")
else()
  set(MRC_PC_INCLUDEDIR "\${prefix}/${CMAKE_INSTALL_INCLUDEDIR}")
endif()
configure_file(pkgconfig/mrcrash.pc.in "${CMAKE_CURRENT_BINARY_DIR}/mrcrash.pc" @ONLY)

install(TARGETS mrcrash mrcrash_static EXPORT mrcrashTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES include/mrcrash.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/mrcrash.pc" DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

include(CMakePackageConfigHelpers)
set(MRC_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/mrcrash)
install(EXPORT mrcrashTargets NAMESPACE mrcrash:: DESTINATION ${MRC_CMAKE_DIR})
configure_package_config_file(cmake/mrcrashConfig.cmake.in
  "${CMAKE_CURRENT_BINARY_DIR}/mrcrashConfig.cmake" INSTALL_DESTINATION ${MRC_CMAKE_DIR})
write_basic_package_version_file("${CMAKE_CURRENT_BINARY_DIR}/mrcrashConfigVersion.cmake"
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMajorVersion)
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/mrcrashConfig.cmake"
  "${CMAKE_CURRENT_BINARY_DIR}/mrcrashConfigVersion.cmake" DESTINATION ${MRC_CMAKE_DIR})

if(MRC_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
