# bench_batch measures a batch run against standalone runs, and, where SUNDIALS CVODE is found
# (examples/common/sundials.cmake, shared with bench_solvers), against CVODE BDF on the same cases;
# without CVODE it is built all the same and says that the comparison is skipped.
include("${CMAKE_CURRENT_LIST_DIR}/common/sundials.cmake")

add_executable(bench_batch "${CMAKE_CURRENT_SOURCE_DIR}/bench_batch.c")
target_link_libraries(bench_batch PRIVATE mrcrash ${MRC_LIBM})
target_compile_options(bench_batch PRIVATE ${MRC_WARNINGS})
if(MRC_HAVE_SUNDIALS)
  target_compile_definitions(bench_batch PRIVATE MRC_HAVE_CVODE=1)
  mrc_link_cvode(bench_batch)
  message(STATUS "bench_batch: with the CVODE comparison (SUNDIALS ${MRC_SUNDIALS_MAJOR}.x)")
else()
  message(STATUS "bench_batch: SUNDIALS CVODE >= 6 not found, built without the CVODE comparison")
endif()
