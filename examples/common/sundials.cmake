# sundials.cmake -- finds SUNDIALS CVODE for the benchmarks that compare against it (bench_solvers,
# bench_batch; Debian: libsundials-dev 6.x or later), once for both: the cached paths, the major
# version in MRC_SUNDIALS_MAJOR (0 when unknown), MRC_HAVE_SUNDIALS (found and >= 6), and
# mrc_link_cvode(target) for its include directories and libraries. The library itself never
# links CVODE.
include_guard(GLOBAL)
find_path(MRC_CVODE_INCLUDE_DIR cvode/cvode.h)
find_path(MRC_SUNDIALS_DENSE_INCLUDE_DIR sunmatrix/sunmatrix_dense.h sunlinsol/sunlinsol_dense.h
          HINTS ${MRC_CVODE_INCLUDE_DIR})
find_library(MRC_SUNDIALS_CVODE_LIBRARY sundials_cvode)
find_library(MRC_SUNDIALS_NVECSERIAL_LIBRARY sundials_nvecserial)
# Since SUNDIALS 5 libsundials_cvode carries the dense matrix and solver itself; link the separate
# libraries too where they exist, for packagings that split them out.
find_library(MRC_SUNDIALS_SUNMATRIXDENSE_LIBRARY sundials_sunmatrixdense)
find_library(MRC_SUNDIALS_SUNLINSOLDENSE_LIBRARY sundials_sunlinsoldense)

set(MRC_SUNDIALS_MAJOR 0)
if(MRC_CVODE_INCLUDE_DIR AND EXISTS "${MRC_CVODE_INCLUDE_DIR}/sundials/sundials_config.h")
  file(STRINGS "${MRC_CVODE_INCLUDE_DIR}/sundials/sundials_config.h" _mrc_sv
       REGEX "^#define SUNDIALS_VERSION_MAJOR [0-9]+")
  string(REGEX REPLACE ".* ([0-9]+)$" "\\1" MRC_SUNDIALS_MAJOR "${_mrc_sv}")
endif()
set(MRC_SUNDIALS_FOUND OFF)
if(MRC_CVODE_INCLUDE_DIR AND MRC_SUNDIALS_DENSE_INCLUDE_DIR AND MRC_SUNDIALS_CVODE_LIBRARY
   AND MRC_SUNDIALS_NVECSERIAL_LIBRARY)
  set(MRC_SUNDIALS_FOUND ON)
endif()
set(MRC_HAVE_SUNDIALS OFF)
if(MRC_SUNDIALS_FOUND AND NOT MRC_SUNDIALS_MAJOR LESS 6)
  set(MRC_HAVE_SUNDIALS ON)
endif()

function(mrc_link_cvode target)
  target_include_directories(${target} SYSTEM PRIVATE ${MRC_CVODE_INCLUDE_DIR} ${MRC_SUNDIALS_DENSE_INCLUDE_DIR})
  target_link_libraries(${target} PRIVATE ${MRC_SUNDIALS_CVODE_LIBRARY} ${MRC_SUNDIALS_NVECSERIAL_LIBRARY})
  foreach(_lib MRC_SUNDIALS_SUNMATRIXDENSE_LIBRARY MRC_SUNDIALS_SUNLINSOLDENSE_LIBRARY)
    if(${_lib})
      target_link_libraries(${target} PRIVATE ${${_lib}})
    endif()
  endforeach()
endfunction()
