# Python binding tests (python/tests/test_*.py, standard library unittest), registered with ctest
# against the shared library just built, one ctest entry per test module and configuration, so
# that both array code paths run:
#   python_<module>           the default python3, numpy used if it has it;
#   python_<module>_no_numpy  the same interpreter with MRCRASH_NO_NUMPY=1 (array('d') path);
#   python_<module>_numpy     another interpreter with numpy (MRC_PYTHON_NUMPY), registered only
#                             when the default one lacks numpy and such an interpreter is found.
# All carry the ctest label `python`. Skipped with a message when no python3 is found. Under
# sanitizers the sanitizer runtime is preloaded into the interpreter (it must come first), leak
# detection off: Python itself keeps memory until exit by design.
find_package(Python3 COMPONENTS Interpreter QUIET)
if(NOT Python3_Interpreter_FOUND)
  message(STATUS "mrcrash: python3 not found, Python binding tests not registered")
  return()
endif()

# The interpreter itself, not a launcher script in front of it (pyenv's shims are shell scripts:
# slow to start, and under a preloaded sanitizer runtime every process of theirs is instrumented).
execute_process(COMMAND ${Python3_EXECUTABLE} -c "import sys; print(sys.executable)"
  OUTPUT_VARIABLE _mrc_python OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE _mrc_rc)
if(NOT _mrc_rc EQUAL 0 OR NOT EXISTS "${_mrc_python}")
  set(_mrc_python "${Python3_EXECUTABLE}")
endif()

set(_mrc_py_src "${PROJECT_SOURCE_DIR}/python")
set(_mrc_py_env
  "MRCRASH_LIBRARY=$<TARGET_FILE:mrcrash>"
  "PYTHONPATH=${_mrc_py_src}"
  "PYTHONDONTWRITEBYTECODE=1"
  "MRCRASH_HEADER=${PROJECT_SOURCE_DIR}/include/mrcrash.h")
# The C example program the tests compare against, where it is built.
if(TARGET table7)
  list(APPEND _mrc_py_env "MRCRASH_TABLE7=$<TARGET_FILE:table7>")
endif()

if(MRC_SANITIZE)
  set(_mrc_rt "")
  foreach(_mrc_san address undefined)
    # clang's AddressSanitizer runtime carries UBSan's too: preloading both would clash.
    if(_mrc_san STREQUAL "undefined" AND MRC_SANITIZE MATCHES "address"
       AND NOT CMAKE_C_COMPILER_ID STREQUAL "GNU")
      continue()
    endif()
    if(MRC_SANITIZE MATCHES "${_mrc_san}")
      if(CMAKE_C_COMPILER_ID STREQUAL "GNU")
        if(_mrc_san STREQUAL "address")
          set(_mrc_rt_name libasan.so)
        else()
          set(_mrc_rt_name libubsan.so)
        endif()
      else()
        if(_mrc_san STREQUAL "address")
          set(_mrc_rt_name libclang_rt.asan-${CMAKE_SYSTEM_PROCESSOR}.so)
        else()
          set(_mrc_rt_name libclang_rt.ubsan_standalone-${CMAKE_SYSTEM_PROCESSOR}.so)
        endif()
      endif()
      execute_process(COMMAND ${CMAKE_C_COMPILER} -print-file-name=${_mrc_rt_name}
        OUTPUT_VARIABLE _mrc_rt_path OUTPUT_STRIP_TRAILING_WHITESPACE)
      if(EXISTS "${_mrc_rt_path}")
        list(APPEND _mrc_rt "${_mrc_rt_path}")
      endif()
    endif()
  endforeach()
  if(NOT _mrc_rt)
    message(STATUS "mrcrash: sanitizer runtime not found, Python binding tests not registered")
    return()
  endif()
  list(JOIN _mrc_rt ":" _mrc_rt)
  list(APPEND _mrc_py_env "LD_PRELOAD=${_mrc_rt}" "ASAN_OPTIONS=detect_leaks=0")
endif()

file(GLOB _mrc_py_tests CONFIGURE_DEPENDS "${_mrc_py_src}/tests/test_*.py")

# Registers every test module, names ending in `suffix`, with an interpreter and extra environment (ARGN).
function(mrc_python_tests suffix interpreter)
  foreach(_mrc_file ${_mrc_py_tests})
    get_filename_component(_mrc_mod "${_mrc_file}" NAME_WE)
    set(_mrc_name "python_${_mrc_mod}${suffix}")
    string(REPLACE "python_test_" "python_" _mrc_name "${_mrc_name}")
    add_test(NAME ${_mrc_name}
      COMMAND ${CMAKE_COMMAND} -E env ${_mrc_py_env} ${ARGN}
              ${interpreter} -m unittest discover -s "${_mrc_py_src}/tests" -p "${_mrc_mod}.py")
    set_tests_properties(${_mrc_name} PROPERTIES LABELS python)
  endforeach()
endfunction()

execute_process(COMMAND ${_mrc_python} -c "import numpy"
  RESULT_VARIABLE _mrc_py_no_numpy OUTPUT_QUIET ERROR_QUIET)
if(_mrc_py_no_numpy EQUAL 0)
  mrc_python_tests("" ${_mrc_python} MRCRASH_EXPECT_NUMPY=1)
else()
  mrc_python_tests("" ${_mrc_python} MRCRASH_EXPECT_NUMPY=0)
endif()
mrc_python_tests("_no_numpy" ${_mrc_python} MRCRASH_NO_NUMPY=1 MRCRASH_EXPECT_NUMPY=0)

if(NOT _mrc_py_no_numpy EQUAL 0)
  # The default interpreter lacks numpy: look for one that has it, so the numpy path runs too.
  if(NOT MRC_PYTHON_NUMPY)
    foreach(_mrc_cand /usr/bin/python3 /usr/local/bin/python3)
      if(EXISTS "${_mrc_cand}" AND NOT _mrc_cand STREQUAL _mrc_python)
        execute_process(COMMAND ${_mrc_cand} -c "import numpy"
          RESULT_VARIABLE _mrc_cand_rc OUTPUT_QUIET ERROR_QUIET)
        if(_mrc_cand_rc EQUAL 0)
          set(MRC_PYTHON_NUMPY "${_mrc_cand}" CACHE FILEPATH "A python3 with numpy for the Python binding tests")
          break()
        endif()
      endif()
    endforeach()
  endif()
  if(MRC_PYTHON_NUMPY)
    mrc_python_tests("_numpy" ${MRC_PYTHON_NUMPY} MRCRASH_EXPECT_NUMPY=1)
  else()
    message(STATUS "mrcrash: no python3 with numpy found, the numpy path of the binding is untested")
  endif()
endif()
