# Example programs: every examples/*.c is one program linked against the shared library, except
# that a program with a cmake file of its own name (bench_solvers.c and bench_solvers.cmake) is
# left to that file, which may need optional dependencies. The `paper` target builds and runs the
# programs that reproduce the paper's tables.
file(GLOB MRC_EXAMPLE_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.c")
foreach(src ${MRC_EXAMPLE_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${name}.cmake")
    continue()
  endif()
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE mrcrash ${MRC_LIBM})
  target_compile_options(${name} PRIVATE ${MRC_WARNINGS})
endforeach()

# Programs run by the `paper` target, in order; each one that exists is included.
set(MRC_PAPER_PROGRAMS mra_characterize table7 table8 table9 table10 table11 table12)
set(MRC_PAPER_COMMANDS "")
set(MRC_PAPER_DEPENDS "")
foreach(p ${MRC_PAPER_PROGRAMS})
  if(TARGET ${p})
    list(APPEND MRC_PAPER_COMMANDS COMMAND $<TARGET_FILE:${p}>)
    list(APPEND MRC_PAPER_DEPENDS ${p})
  endif()
endforeach()
if(NOT MRC_PAPER_COMMANDS)
  set(MRC_PAPER_COMMANDS COMMAND ${CMAKE_COMMAND} -E echo "no table program is built yet")
endif()
add_custom_target(paper ${MRC_PAPER_COMMANDS} DEPENDS ${MRC_PAPER_DEPENDS}
  COMMENT "Reproducing the paper's tables" USES_TERMINAL VERBATIM)

file(GLOB MRC_EXAMPLE_CMAKE CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cmake")
foreach(f ${MRC_EXAMPLE_CMAKE})
  include(${f})
endforeach()

# Programs inside other simulators (hosts/*.cmake), each built only when its host is found.
include("${CMAKE_CURRENT_SOURCE_DIR}/hosts/mujoco.cmake")
