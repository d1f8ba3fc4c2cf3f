# Fuzzing layer. Always: one plain replay driver per harness (replay.c + the harness, normal
# compiler, no libFuzzer), registered in ctest over the harness's seed corpus (corpus/<harness>)
# and every input that ever found a defect (regress/<harness>). With -DMRC_FUZZ=ON and clang: the
# libFuzzer harnesses themselves (fuzz_<harness>), built with ASan/UBSan over the library sources so
# that coverage guides the fuzzer through the library. tests/fuzz/run.sh builds and runs those.
# Inputs in pending/<harness> still show a defect that is not fixed yet and are not replayed.
set(MRC_FUZZ_HARNESSES mra net ode opt)
option(MRC_FUZZ "Build the libFuzzer harnesses (needs clang)" OFF)

foreach(h ${MRC_FUZZ_HARNESSES})
  add_executable(fuzz_replay_${h} replay.c fuzz_${h}.c fuzz_common.c)
  target_link_libraries(fuzz_replay_${h} PRIVATE mrcrash_static ${MRC_LIBM})
  target_compile_options(fuzz_replay_${h} PRIVATE ${MRC_WARNINGS})
  # the folders are read when the test runs: an input added to regress/<h> needs no reconfigure
  add_test(NAME fuzz_replay_${h} COMMAND fuzz_replay_${h} "${CMAKE_CURRENT_SOURCE_DIR}/corpus/${h}"
                                                   "${CMAKE_CURRENT_SOURCE_DIR}/regress/${h}")
endforeach()

if(MRC_FUZZ)
  if(NOT CMAKE_C_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "MRC_FUZZ needs clang (libFuzzer): configure with CC=clang")
  endif()
  set(_fuzz_flags -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer -g)
  foreach(h ${MRC_FUZZ_HARNESSES})
    add_executable(fuzz_${h} fuzz_${h}.c fuzz_common.c ${MRC_SOURCES})
    target_include_directories(fuzz_${h} PRIVATE ${PROJECT_SOURCE_DIR}/include)
    target_compile_options(fuzz_${h} PRIVATE ${MRC_WARNINGS} ${_fuzz_flags})
    target_link_options(fuzz_${h} PRIVATE ${_fuzz_flags})
    if(MRC_LIBM)
      target_link_libraries(fuzz_${h} PRIVATE m)
    endif()
  endforeach()
endif()
