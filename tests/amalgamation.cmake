# Single-file drop-in test: consumers/dropin.c compiled with the generated amalgamation alone
# (mrcrash.c + mrcrash.h from the `amalgamation` target, `cc -std=c99 -pedantic`) must print the
# same numbers, to the last bit (%.17g), as the same program linked to the library build.
find_program(MRC_BASH bash)
add_executable(dropin_library consumers/dropin.c)
target_link_libraries(dropin_library PRIVATE mrcrash ${MRC_LIBM})
target_compile_options(dropin_library PRIVATE ${MRC_WARNINGS})
add_dependencies(dropin_library amalgamation)
if(MRC_BASH AND CMAKE_C_COMPILER_ID MATCHES "GNU|Clang")
  add_test(NAME amalgamation_dropin COMMAND ${MRC_BASH} "${CMAKE_CURRENT_SOURCE_DIR}/consumers/consume.sh"
    dropin "${MRC_AMALGAMATION_DIR}" $<TARGET_FILE:dropin_library>)
  set_tests_properties(amalgamation_dropin PROPERTIES ENVIRONMENT "CC=${CMAKE_C_COMPILER}" LABELS consumer)
else()
  message(STATUS "amalgamation_dropin: needs bash and a GNU-style C compiler; not registered")
endif()

# Linkage of the drop-in: compiled alone to an object, it defines as globals exactly the header's
# MRC_API functions, so every internal mrc__* name is static (abi/check_amalgamation.cmake).
if(CMAKE_NM AND CMAKE_C_COMPILER_ID MATCHES "GNU|Clang")
  add_test(NAME amalgamation_linkage COMMAND ${CMAKE_COMMAND}
    "-DHEADER=${PROJECT_SOURCE_DIR}/include/mrcrash.h" "-DSOURCE=${MRC_AMALGAMATION_DIR}/mrcrash.c"
    "-DCC=${CMAKE_C_COMPILER}" "-DNM=${CMAKE_NM}" "-DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/amalgamation_linkage"
    -P "${CMAKE_CURRENT_SOURCE_DIR}/abi/check_amalgamation.cmake")
else()
  message(STATUS "amalgamation_linkage: needs nm and a GNU-style C compiler; not registered")
endif()
