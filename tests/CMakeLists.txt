# Unit tests: every tests/test_*.c is one cmocka program, linked against the shared library and
# run by ctest. cmocka is found through its CMake package or, as on Debian's 1.1.5, pkg-config.
find_package(cmocka CONFIG QUIET)
if(TARGET cmocka::cmocka)
  set(MRC_CMOCKA cmocka::cmocka)
else()
  find_package(PkgConfig QUIET)
  if(PkgConfig_FOUND)
    pkg_check_modules(CMOCKA QUIET IMPORTED_TARGET cmocka)
  endif()
  if(CMOCKA_FOUND)
    set(MRC_CMOCKA PkgConfig::CMOCKA)
  else()
    find_path(CMOCKA_INCLUDE_DIR cmocka.h)
    find_library(CMOCKA_LIBRARY cmocka)
    if(CMOCKA_INCLUDE_DIR AND CMOCKA_LIBRARY)
      add_library(mrc_cmocka INTERFACE)
      target_include_directories(mrc_cmocka INTERFACE ${CMOCKA_INCLUDE_DIR})
      target_link_libraries(mrc_cmocka INTERFACE ${CMOCKA_LIBRARY})
      set(MRC_CMOCKA mrc_cmocka)
    endif()
  endif()
endif()

# The Octave host (MEX file and tests) needs no cmocka.
include(${CMAKE_CURRENT_SOURCE_DIR}/hosts/octave.cmake)
add_subdirectory(fuzz) # fuzz harnesses' replay drivers (need no cmocka), and with MRC_FUZZ=ON the harnesses

# Without cmocka the library and examples still build (the paper's tables need no test
# framework); the test command (tests/run_all.sh) sets MRC_REQUIRE_TESTS so that a missing
# cmocka fails there instead of running a partial suite.
option(MRC_REQUIRE_TESTS "Fail the configuration when cmocka is missing" OFF)
if(NOT MRC_CMOCKA)
  if(MRC_REQUIRE_TESTS)
    message(FATAL_ERROR "cmocka not found: install libcmocka-dev (Debian), or configure with -DBUILD_TESTING=OFF")
  endif()
  message(WARNING "cmocka not found: the unit tests are not built (install libcmocka-dev)")
  return()
endif()

file(GLOB MRC_TEST_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/test_*.c")
foreach(src ${MRC_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE mrcrash ${MRC_CMOCKA} ${MRC_LIBM})
  target_compile_options(${name} PRIVATE ${MRC_WARNINGS})
  add_test(NAME ${name} COMMAND ${name})
endforeach()

# Further test groups (consumers, header hygiene, Python) add themselves from their own files.
file(GLOB MRC_TEST_CMAKE CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cmake")
foreach(f ${MRC_TEST_CMAKE})
  include(${f})
endforeach()
