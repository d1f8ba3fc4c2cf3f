# Octave host: builds the MEX gateway (matlab/mrcrash_mex.c) with `mkoctfile --mex` against the
# shared library just built, into <build>/matlab/mrcrash_mex.mex, and registers the Octave tests
# (tests/hosts/octave/test_*.m, ctest label `octave`), each run by octave-cli with matlab/,
# matlab/examples/ and the MEX file on the path. Without octave-cli and mkoctfile (Debian: octave,
# liboctave-dev; tests/hosts/install_octave.sh), under sanitizers (the interpreter itself is not
# instrumented), or without the example programs the tests compare with, one test `octave` is
# registered instead that reports why and is counted as skipped.
find_program(MRC_OCTAVE_CLI NAMES octave-cli octave)
find_program(MRC_MKOCTFILE NAMES mkoctfile)

set(_mrc_oct_skip "")
if(NOT MRC_OCTAVE_CLI OR NOT MRC_MKOCTFILE)
  set(_mrc_oct_skip "octave-cli or mkoctfile not found: Octave tests skipped (install with tests/hosts/install_octave.sh)")
elseif(MRC_SANITIZE)
  set(_mrc_oct_skip "Octave tests skipped under sanitizers (MRC_SANITIZE=${MRC_SANITIZE})")
endif()

# The one test registered in place of the Octave tests, saying why they do not run.
macro(mrc_octave_skipped why)
  message(STATUS "mrcrash: ${why}")
  find_program(MRC_SH sh)
  if(MRC_SH)
    add_test(NAME octave COMMAND ${MRC_SH} -c "echo '${why}'; exit 77")
    set_tests_properties(octave PROPERTIES SKIP_RETURN_CODE 77 LABELS octave)
  endif()
endmacro()
if(_mrc_oct_skip)
  mrc_octave_skipped("${_mrc_oct_skip}")
  return()
endif()

# The MEX file. mkoctfile compiles with Octave's own flags; the gateway finds the library by rpath.
set(_mrc_mex_dir "${PROJECT_BINARY_DIR}/matlab")
set(_mrc_mex "${_mrc_mex_dir}/mrcrash_mex.mex")
set(_mrc_mex_src "${PROJECT_SOURCE_DIR}/matlab/mrcrash_mex.c")
file(MAKE_DIRECTORY "${_mrc_mex_dir}")
add_custom_command(OUTPUT "${_mrc_mex}"
  COMMAND ${MRC_MKOCTFILE} --mex "-I${PROJECT_SOURCE_DIR}/include" "${_mrc_mex_src}"
          "-L$<TARGET_FILE_DIR:mrcrash>" -lmrcrash "-Wl,-rpath,$<TARGET_FILE_DIR:mrcrash>" -o "${_mrc_mex}"
  DEPENDS "${_mrc_mex_src}" "${PROJECT_SOURCE_DIR}/include/mrcrash.h" mrcrash
  WORKING_DIRECTORY "${_mrc_mex_dir}"
  COMMENT "Building the MEX gateway with mkoctfile --mex" VERBATIM)
add_custom_target(mrcrash_mex ALL DEPENDS "${_mrc_mex}")

if(NOT TARGET table7 OR NOT TARGET mra_characterize OR NOT TARGET mrc_paper)
  mrc_octave_skipped("Octave tests need the example programs (table7, mra_characterize): skipped")
  return()
endif()

# The C reference of table7_csv.m: the consistent cells of Table 7 at full precision.
add_executable(table7_values "${CMAKE_CURRENT_LIST_DIR}/table7_values.c")
target_link_libraries(table7_values PRIVATE mrc_paper)
target_compile_options(table7_values PRIVATE ${MRC_WARNINGS})

set(_mrc_oct_paths "${PROJECT_SOURCE_DIR}/matlab" "${PROJECT_SOURCE_DIR}/matlab/examples"
    "${_mrc_mex_dir}" "${CMAKE_CURRENT_LIST_DIR}/octave")
string(REPLACE ";" "','" _mrc_oct_addpath "${_mrc_oct_paths}")
file(GLOB _mrc_oct_tests CONFIGURE_DEPENDS "${CMAKE_CURRENT_LIST_DIR}/octave/test_*.m")
foreach(t ${_mrc_oct_tests})
  get_filename_component(name ${t} NAME_WE)
  add_test(NAME octave_${name}
    COMMAND ${MRC_OCTAVE_CLI} --no-gui --norc --quiet --no-history
            --eval "addpath('${_mrc_oct_addpath}'); ${name}")
  set_tests_properties(octave_${name} PROPERTIES LABELS octave TIMEOUT 300
    ENVIRONMENT "MRCRASH_REPO=${PROJECT_SOURCE_DIR};MRCRASH_MEX_DIR=${_mrc_mex_dir};MRCRASH_TABLE7=$<TARGET_FILE:table7>;MRCRASH_TABLE7_VALUES=$<TARGET_FILE:table7_values>;MRCRASH_MRA_CHARACTERIZE=$<TARGET_FILE:mra_characterize>"
    # the tests print this line when they pass; a failing one prints its numbers instead
    PASS_REGULAR_EXPRESSION "${name}: ok")
endforeach()
