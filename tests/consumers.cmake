# Consumer tests: install the build into a temporary prefix (a ctest fixture), then build and run
# programs outside the source tree the ways a user would: C through pkg-config against the shared
# library, C linked fully static through pkg-config --static, C++17 through
# find_package(mrcrash 1 CONFIG) against both library targets, and C with mrcrash pulled in by
# add_subdirectory(). The steps live in consumers/consume.sh. An installed sanitizer build cannot be
# consumed without the same instrumentation (and a static link is impossible with it), so these
# tests exist in uninstrumented builds only.
find_program(MRC_BASH bash)
find_program(MRC_PKG_CONFIG NAMES pkg-config pkgconf)
if(NOT CMAKE_CXX_COMPILER_LOADED)
  include(CheckLanguage)
  check_language(CXX)
  if(CMAKE_CXX_COMPILER)
    enable_language(CXX)
  endif()
endif()

if(MRC_SANITIZE)
  message(STATUS "consumer tests: not registered in a sanitizer build (MRC_SANITIZE=${MRC_SANITIZE})")
elseif(NOT MRC_BASH OR NOT MRC_INSTALL OR WIN32)
  message(STATUS "consumer tests: need bash and the install rules; not registered")
else()
  set(MRC_CONSUME "${CMAKE_CURRENT_SOURCE_DIR}/consumers/consume.sh")
  set(MRC_CONSUMER_PREFIX "${CMAKE_CURRENT_BINARY_DIR}/consumer-prefix")
  math(EXPR _mrc_next_minor "${PROJECT_VERSION_MINOR} + 1")
  set(MRC_CONSUMER_ENV
    "CC=${CMAKE_C_COMPILER}" "CMAKE=${CMAKE_COMMAND}" "PKG_CONFIG=${MRC_PKG_CONFIG}"
    "MRC_NEWER_MINOR=${PROJECT_VERSION_MAJOR}.${_mrc_next_minor}")
  if(CMAKE_CXX_COMPILER)
    list(APPEND MRC_CONSUMER_ENV "CXX=${CMAKE_CXX_COMPILER}")
  endif()

  add_test(NAME consumer_install
    COMMAND ${MRC_BASH} ${MRC_CONSUME} install "${PROJECT_BINARY_DIR}" "${MRC_CONSUMER_PREFIX}" $<CONFIG>)
  add_test(NAME consumer_clean COMMAND ${MRC_BASH} ${MRC_CONSUME} clean "${MRC_CONSUMER_PREFIX}")
  set_tests_properties(consumer_install PROPERTIES FIXTURES_SETUP mrc_installed)
  set_tests_properties(consumer_clean PROPERTIES FIXTURES_CLEANUP mrc_installed)
  set(_mrc_consumer_tests consumer_install consumer_clean)

  if(MRC_PKG_CONFIG)
    add_test(NAME consumer_pkgconfig COMMAND ${MRC_BASH} ${MRC_CONSUME} pkgconfig "${MRC_CONSUMER_PREFIX}")
    add_test(NAME consumer_static COMMAND ${MRC_BASH} ${MRC_CONSUME} static "${MRC_CONSUMER_PREFIX}")
    list(APPEND _mrc_consumer_tests consumer_pkgconfig consumer_static)
    set_tests_properties(consumer_pkgconfig consumer_static PROPERTIES FIXTURES_REQUIRED mrc_installed)
  else()
    message(WARNING "consumer tests: pkg-config not found, the pkg-config and static consumers are not tested")
  endif()
  if(CMAKE_CXX_COMPILER)
    add_test(NAME consumer_cmake_cxx17 COMMAND ${MRC_BASH} ${MRC_CONSUME} cmake "${MRC_CONSUMER_PREFIX}")
    list(APPEND _mrc_consumer_tests consumer_cmake_cxx17)
    set_tests_properties(consumer_cmake_cxx17 PROPERTIES FIXTURES_REQUIRED mrc_installed)
  else()
    message(WARNING "consumer tests: no C++ compiler (install g++), the find_package consumer is not tested")
  endif()
  add_test(NAME consumer_subdirectory COMMAND ${MRC_BASH} ${MRC_CONSUME} subdir "${PROJECT_SOURCE_DIR}")
  list(APPEND _mrc_consumer_tests consumer_subdirectory)
  set_tests_properties(${_mrc_consumer_tests} PROPERTIES ENVIRONMENT "${MRC_CONSUMER_ENV}" LABELS consumer)
endif()
