# bench_batch measures a batch run against standalone runs, and, where SUNDIALS CVODE is found
# (Debian: libsundials-dev 6.x or later, looked up as bench_solvers.cmake does, with the same
# cached variables), against CVODE BDF on the same cases; without CVODE it is built all the same
# and says that the comparison is skipped. The library itself never links CVODE.
find_path(MRC_CVODE_INCLUDE_DIR cvode/cvode.h)
find_path(MRC_SUNDIALS_DENSE_INCLUDE_DIR sunmatrix/sunmatrix_dense.h sunlinsol/sunlinsol_dense.h
          HINTS ${MRC_CVODE_INCLUDE_DIR})
find_library(MRC_SUNDIALS_CVODE_LIBRARY sundials_cvode)
find_library(MRC_SUNDIALS_NVECSERIAL_LIBRARY sundials_nvecserial)
find_library(MRC_SUNDIALS_SUNMATRIXDENSE_LIBRARY sundials_sunmatrixdense)
find_library(MRC_SUNDIALS_SUNLINSOLDENSE_LIBRARY sundials_sunlinsoldense)

set(_mrc_bb_major 0)
if(MRC_CVODE_INCLUDE_DIR AND EXISTS "${MRC_CVODE_INCLUDE_DIR}/sundials/sundials_config.h")
  file(STRINGS "${MRC_CVODE_INCLUDE_DIR}/sundials/sundials_config.h" _mrc_bb_sv
       REGEX "^#define SUNDIALS_VERSION_MAJOR [0-9]+")
  string(REGEX REPLACE ".* ([0-9]+)$" "\\1" _mrc_bb_major "${_mrc_bb_sv}")
endif()

add_executable(bench_batch "${CMAKE_CURRENT_SOURCE_DIR}/bench_batch.c")
target_link_libraries(bench_batch PRIVATE mrcrash ${MRC_LIBM})
target_compile_options(bench_batch PRIVATE ${MRC_WARNINGS})
if(MRC_CVODE_INCLUDE_DIR AND MRC_SUNDIALS_DENSE_INCLUDE_DIR AND MRC_SUNDIALS_CVODE_LIBRARY
   AND MRC_SUNDIALS_NVECSERIAL_LIBRARY AND NOT _mrc_bb_major LESS 6)
  target_compile_definitions(bench_batch PRIVATE MRC_HAVE_CVODE=1)
  target_include_directories(bench_batch SYSTEM PRIVATE ${MRC_CVODE_INCLUDE_DIR} ${MRC_SUNDIALS_DENSE_INCLUDE_DIR})
  target_link_libraries(bench_batch PRIVATE ${MRC_SUNDIALS_CVODE_LIBRARY} ${MRC_SUNDIALS_NVECSERIAL_LIBRARY})
  foreach(_lib MRC_SUNDIALS_SUNMATRIXDENSE_LIBRARY MRC_SUNDIALS_SUNLINSOLDENSE_LIBRARY)
    if(${_lib})
      target_link_libraries(bench_batch PRIVATE ${${_lib}})
    endif()
  endforeach()
  message(STATUS "bench_batch: with the CVODE comparison (SUNDIALS ${_mrc_bb_major}.x)")
else()
  message(STATUS "bench_batch: SUNDIALS CVODE >= 6 not found, built without the CVODE comparison")
endif()
