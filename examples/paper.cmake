# The programs that reproduce the paper's tables and figure data share one static helper library
# (common/: settings, command line, runs and their peaks, tables, the rules about published values,
# printing, the list of deviations, weighted product tables, and a table program's frame).
add_library(mrc_paper STATIC
  ${CMAKE_CURRENT_SOURCE_DIR}/common/settings.c
  ${CMAKE_CURRENT_SOURCE_DIR}/common/cli.c
  ${CMAKE_CURRENT_SOURCE_DIR}/common/runs.c
  ${CMAKE_CURRENT_SOURCE_DIR}/common/table.c
  ${CMAKE_CURRENT_SOURCE_DIR}/common/published.c
  ${CMAKE_CURRENT_SOURCE_DIR}/common/print.c
  ${CMAKE_CURRENT_SOURCE_DIR}/common/deviations.c
  ${CMAKE_CURRENT_SOURCE_DIR}/common/wpm_tables.c
  ${CMAKE_CURRENT_SOURCE_DIR}/common/paper.c)
target_include_directories(mrc_paper PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/common)
target_link_libraries(mrc_paper PUBLIC mrcrash)
if(MRC_LIBM)
  target_link_libraries(mrc_paper PUBLIC ${MRC_LIBM})
endif()
target_compile_options(mrc_paper PRIVATE ${MRC_WARNINGS})
foreach(p table7 table8 table9 table10 table11 table12 fig_data)
  if(TARGET ${p})
    target_link_libraries(${p} PRIVATE mrc_paper)
  endif()
endforeach()

# docs/paper.md, the reproduction report, regenerated from the programs' output.
find_program(MRC_BASH_FOR_DOCS bash)
if(MRC_BASH_FOR_DOCS AND TARGET table7 AND TARGET table12)
  add_custom_target(paper_md
    COMMAND ${MRC_BASH_FOR_DOCS} "${PROJECT_SOURCE_DIR}/docs/make_paper_md.sh" "${PROJECT_BINARY_DIR}"
    DEPENDS table7 table8 table9 table10 table11 table12
    COMMENT "Writing docs/paper.md from the table programs" VERBATIM)
endif()
