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

# Built on its own, mrcrash builds its tests and examples and installs itself; pulled into another
# project with add_subdirectory() it builds the library targets only, unless asked for more.
if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
  set(MRC_TOP_LEVEL ON)
else()
  set(MRC_TOP_LEVEL OFF)
endif()

option(MRC_WERROR "Treat warnings as errors" OFF)
option(MRC_BUILD_EXAMPLES "Build the example programs" ${MRC_TOP_LEVEL})
option(MRC_INSTALL "Generate the install rules" ${MRC_TOP_LEVEL})
if(MRC_TOP_LEVEL)
  include(CTest)
endif()
set(MRC_SANITIZE "" CACHE STRING "Sanitizers for every target, e.g. address,undefined")

if(MRC_TOP_LEVEL AND NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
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

# Shared library: hidden visibility plus a version script, so only mrc_* is exported. Consumers
# get MRC_SHARED, which selects dllimport on Windows and is harmless elsewhere.
add_library(mrcrash SHARED ${MRC_SOURCES})
target_include_directories(mrcrash PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_definitions(mrcrash PRIVATE MRC_SHARED_BUILD INTERFACE MRC_SHARED)
target_compile_options(mrcrash PRIVATE ${MRC_WARNINGS})
set_target_properties(mrcrash PROPERTIES
  C_VISIBILITY_PRESET hidden
  VERSION ${PROJECT_VERSION}
  SOVERSION ${MRC_ABI}
  LINK_DEPENDS "${MRC_MAP}")
if(CMAKE_C_COMPILER_ID MATCHES "GNU|Clang" AND NOT APPLE)
  target_link_options(mrcrash PRIVATE "-Wl,--version-script=${MRC_MAP}" "-Wl,--no-undefined")
endif()

# Link-time optimisation of the shared library in optimised builds, where the toolchain has it: the
# work of a crash run's step crosses files (the stepper, the run, its peaks and monitors, the
# formulation), and inlined across them a crash costs 2-3 % less (docs/performance.md, "The
# build"). The results are the same to the last bit. The static library stays without it: its
# objects would carry one compiler's intermediate code, which another compiler, or a link without
# that compiler's plugin, cannot use.
option(MRC_LTO "Link-time optimisation of the shared library in optimised builds" ON)
if(MRC_LTO AND NOT MRC_SANITIZE)
  include(CheckIPOSupported)
  check_ipo_supported(RESULT MRC_LTO_SUPPORTED OUTPUT _mrc_lto_why LANGUAGES C)
  if(MRC_LTO_SUPPORTED)
    foreach(_mrc_config RELEASE RELWITHDEBINFO MINSIZEREL)
      set_property(TARGET mrcrash PROPERTY INTERPROCEDURAL_OPTIMIZATION_${_mrc_config} TRUE)
    endforeach()
  else()
    message(STATUS "mrcrash: the shared library is built without link-time optimisation: ${_mrc_lto_why}")
  endif()
endif()

# Static library, same object code apart from the export attribute (MRC_API is empty here). libm is
# named, not given as the path found here, so the exported package stays relocatable and a
# fully static link (-static) picks libm.a.
add_library(mrcrash_static STATIC ${MRC_SOURCES})
target_include_directories(mrcrash_static PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_options(mrcrash_static PRIVATE ${MRC_WARNINGS})
set_target_properties(mrcrash_static PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME mrcrash_static)
if(MSVC)
  set_target_properties(mrcrash_static PROPERTIES OUTPUT_NAME mrcrash_static) # mrcrash.lib is the import library
else()
  set_target_properties(mrcrash_static PROPERTIES OUTPUT_NAME mrcrash)
endif()
if(MRC_LIBM)
  target_link_libraries(mrcrash PRIVATE m)
  target_link_libraries(mrcrash_static PRIVATE m) # a static library's PRIVATE deps still reach its users' link
endif()

add_library(mrcrash::mrcrash ALIAS mrcrash)
add_library(mrcrash::mrcrash_static ALIAS mrcrash_static)

# Single-file drop-in (stb/SQLite style): mrcrash.c with every src/*.c and the private headers
# inlined, next to a copy of mrcrash.h, in <build>/amalgamation. Generated from src/ on every
# change, never kept in the repository.
set(MRC_AMALGAMATION_DIR "${CMAKE_CURRENT_BINARY_DIR}/amalgamation")
file(GLOB MRC_PRIVATE_HEADERS CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/src/*.h")
add_custom_command(
  OUTPUT "${MRC_AMALGAMATION_DIR}/mrcrash.c" "${MRC_AMALGAMATION_DIR}/mrcrash.h"
  COMMAND ${CMAKE_COMMAND} "-DMRC_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}"
          "-DMRC_OUTPUT_DIR=${MRC_AMALGAMATION_DIR}" -P "${CMAKE_CURRENT_SOURCE_DIR}/cmake/amalgamate.cmake"
  DEPENDS ${MRC_SOURCES} ${MRC_PRIVATE_HEADERS} "${CMAKE_CURRENT_SOURCE_DIR}/include/mrcrash.h"
          "${CMAKE_CURRENT_SOURCE_DIR}/cmake/amalgamate.cmake"
  COMMENT "Generating the single-file drop-in amalgamation/mrcrash.c" VERBATIM)
add_custom_target(amalgamation ALL DEPENDS "${MRC_AMALGAMATION_DIR}/mrcrash.c")

if(MRC_INSTALL)
  # pkg-config file. The relative install directories are joined to ${prefix}; the prefix itself is
  # only known when installing (cmake --install --prefix may override the configured one), so the
  # file is configured twice: now for everything else, and by the install step for the prefix.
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
  set(MRC_PC_PREFIX "@MRC_PC_PREFIX@") # left for the install step
  configure_file(pkgconfig/mrcrash.pc.in "${CMAKE_CURRENT_BINARY_DIR}/pkgconfig/mrcrash.pc.in" @ONLY)
  install(CODE "
    set(MRC_PC_PREFIX \"\${CMAKE_INSTALL_PREFIX}\")
    configure_file(\"${CMAKE_CURRENT_BINARY_DIR}/pkgconfig/mrcrash.pc.in\"
                   \"${CMAKE_CURRENT_BINARY_DIR}/pkgconfig/mrcrash.pc\" @ONLY)")

  install(TARGETS mrcrash mrcrash_static EXPORT mrcrashTargets
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  install(FILES include/mrcrash.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(FILES "${CMAKE_CURRENT_BINARY_DIR}/pkgconfig/mrcrash.pc" DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

  # CMake package: find_package(mrcrash 1 CONFIG) accepts any installed 1.x at least as new as asked.
  include(CMakePackageConfigHelpers)
  set(MRC_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/mrcrash)
  install(EXPORT mrcrashTargets NAMESPACE mrcrash:: DESTINATION ${MRC_CMAKE_DIR})
  configure_package_config_file(cmake/mrcrashConfig.cmake.in
    "${CMAKE_CURRENT_BINARY_DIR}/mrcrashConfig.cmake" INSTALL_DESTINATION ${MRC_CMAKE_DIR})
  write_basic_package_version_file("${CMAKE_CURRENT_BINARY_DIR}/mrcrashConfigVersion.cmake"
    VERSION ${PROJECT_VERSION} COMPATIBILITY SameMajorVersion)
  install(FILES "${CMAKE_CURRENT_BINARY_DIR}/mrcrashConfig.cmake"
    "${CMAKE_CURRENT_BINARY_DIR}/mrcrashConfigVersion.cmake" DESTINATION ${MRC_CMAKE_DIR})
endif()

if(MRC_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(MRC_TOP_LEVEL AND BUILD_TESTING)
  add_subdirectory(tests)
endif()
