# bench_solvers compares mrcrash's integrators with SUNDIALS CVODE and GSL, so it is the one
# program that needs libraries beyond libm. It is built only when both are found (Debian:
# libsundials-dev 6.x and libgsl-dev); otherwise configuration says so and goes on. The library
# itself never links either.
find_path(MRC_CVODE_INCLUDE_DIR cvode/cvode.h)
find_path(MRC_SUNDIALS_DENSE_INCLUDE_DIR sunmatrix/sunmatrix_dense.h sunlinsol/sunlinsol_dense.h
          HINTS ${MRC_CVODE_INCLUDE_DIR})
find_library(MRC_SUNDIALS_CVODE_LIBRARY sundials_cvode)
find_library(MRC_SUNDIALS_NVECSERIAL_LIBRARY sundials_nvecserial)
# Since SUNDIALS 5 libsundials_cvode carries the dense matrix and solver itself; link the separate
# libraries too where they exist, for packagings that split them out.
find_library(MRC_SUNDIALS_SUNMATRIXDENSE_LIBRARY sundials_sunmatrixdense)
find_library(MRC_SUNDIALS_SUNLINSOLDENSE_LIBRARY sundials_sunlinsoldense)
find_package(GSL QUIET)

set(_mrc_bench_missing "")
set(_mrc_sundials_major 0)
if(MRC_CVODE_INCLUDE_DIR AND EXISTS "${MRC_CVODE_INCLUDE_DIR}/sundials/sundials_config.h")
  file(STRINGS "${MRC_CVODE_INCLUDE_DIR}/sundials/sundials_config.h" _mrc_sv
       REGEX "^#define SUNDIALS_VERSION_MAJOR [0-9]+")
  string(REGEX REPLACE ".* ([0-9]+)$" "\\1" _mrc_sundials_major "${_mrc_sv}")
endif()
if(NOT MRC_CVODE_INCLUDE_DIR OR NOT MRC_SUNDIALS_DENSE_INCLUDE_DIR OR NOT MRC_SUNDIALS_CVODE_LIBRARY
   OR NOT MRC_SUNDIALS_NVECSERIAL_LIBRARY)
  list(APPEND _mrc_bench_missing "SUNDIALS CVODE (libsundials-dev)")
elseif(_mrc_sundials_major LESS 6)
  list(APPEND _mrc_bench_missing "SUNDIALS >= 6 (found major version ${_mrc_sundials_major})")
endif()
if(NOT GSL_FOUND)
  list(APPEND _mrc_bench_missing "GSL (libgsl-dev)")
endif()

if(_mrc_bench_missing)
  string(REPLACE ";" " and " _mrc_bench_missing "${_mrc_bench_missing}")
  message(STATUS "bench_solvers will not be built: ${_mrc_bench_missing} not found")
else()
  add_executable(bench_solvers "${CMAKE_CURRENT_SOURCE_DIR}/bench_solvers.c")
  target_include_directories(bench_solvers SYSTEM PRIVATE ${MRC_CVODE_INCLUDE_DIR} ${MRC_SUNDIALS_DENSE_INCLUDE_DIR})
  target_link_libraries(bench_solvers PRIVATE mrcrash ${MRC_SUNDIALS_CVODE_LIBRARY} ${MRC_SUNDIALS_NVECSERIAL_LIBRARY})
  foreach(_lib MRC_SUNDIALS_SUNMATRIXDENSE_LIBRARY MRC_SUNDIALS_SUNLINSOLDENSE_LIBRARY)
    if(${_lib})
      target_link_libraries(bench_solvers PRIVATE ${${_lib}})
    endif()
  endforeach()
  target_link_libraries(bench_solvers PRIVATE GSL::gsl ${MRC_LIBM})
  target_compile_options(bench_solvers PRIVATE ${MRC_WARNINGS})
  message(STATUS "bench_solvers: SUNDIALS ${_mrc_sundials_major}.x from ${MRC_SUNDIALS_CVODE_LIBRARY}, GSL ${GSL_VERSION}")
endif()
