# bench_solvers compares mrcrash's integrators with SUNDIALS CVODE and GSL, so it is the one
# program that needs libraries beyond libm. It is built only when both are found (Debian:
# libsundials-dev 6.x and libgsl-dev); otherwise configuration says so and goes on. The library
# itself never links either.
include("${CMAKE_CURRENT_LIST_DIR}/common/sundials.cmake")
find_package(GSL QUIET)

set(_mrc_bench_missing "")
if(NOT MRC_SUNDIALS_FOUND)
  list(APPEND _mrc_bench_missing "SUNDIALS CVODE (libsundials-dev)")
elseif(MRC_SUNDIALS_MAJOR LESS 6)
  list(APPEND _mrc_bench_missing "SUNDIALS >= 6 (found major version ${MRC_SUNDIALS_MAJOR})")
endif()
if(NOT GSL_FOUND)
  list(APPEND _mrc_bench_missing "GSL (libgsl-dev)")
endif()

if(_mrc_bench_missing)
  string(REPLACE ";" " and " _mrc_bench_missing "${_mrc_bench_missing}")
  message(STATUS "bench_solvers will not be built: ${_mrc_bench_missing} not found")
else()
  add_executable(bench_solvers "${CMAKE_CURRENT_SOURCE_DIR}/bench_solvers.c")
  target_link_libraries(bench_solvers PRIVATE mrcrash)
  mrc_link_cvode(bench_solvers)
  target_link_libraries(bench_solvers PRIVATE GSL::gsl ${MRC_LIBM})
  target_compile_options(bench_solvers PRIVATE ${MRC_WARNINGS})
  message(STATUS "bench_solvers: SUNDIALS ${MRC_SUNDIALS_MAJOR}.x from ${MRC_SUNDIALS_CVODE_LIBRARY}, GSL ${GSL_VERSION}")
endif()
