# The MRA inside MuJoCo (mujoco_crash, docs/hosts.md): built only when MuJoCo's header and library
# are found (Debian: libmujoco-dev; tests/hosts/install_mujoco.sh installs it). The library never
# depends on MuJoCo. Its ctest tests compare the host's run with the library's; without MuJoCo the
# tests are still registered and report themselves skipped, so a missing host never passes silently.
option(MRC_WITH_MUJOCO "Build the MuJoCo host example when MuJoCo is found" ON)
if(MRC_WITH_MUJOCO)
  find_path(MRC_MUJOCO_INCLUDE_DIR mujoco/mujoco.h)
  find_library(MRC_MUJOCO_LIBRARY mujoco)
endif()
set(_mrc_hosts "${CMAKE_CURRENT_LIST_DIR}")
set(_mrc_host_tests "${PROJECT_SOURCE_DIR}/tests/hosts")

if(MRC_WITH_MUJOCO AND MRC_MUJOCO_INCLUDE_DIR AND MRC_MUJOCO_LIBRARY)
  add_executable(mujoco_crash "${_mrc_hosts}/mujoco_crash.c" "${_mrc_hosts}/mujoco_host.c")
  target_include_directories(mujoco_crash SYSTEM PRIVATE "${MRC_MUJOCO_INCLUDE_DIR}")
  target_link_libraries(mujoco_crash PRIVATE mrcrash "${MRC_MUJOCO_LIBRARY}" ${MRC_LIBM})
  target_compile_options(mujoco_crash PRIVATE ${MRC_WARNINGS})
  set(_mrc_mujoco_exe "$<TARGET_FILE:mujoco_crash>")
else()
  message(STATUS "MuJoCo not found or MRC_WITH_MUJOCO off: examples/hosts/mujoco_crash is not built "
                 "(tests/hosts/install_mujoco.sh installs libmujoco-dev)")
  set(_mrc_mujoco_exe "")
endif()

if(MRC_TOP_LEVEL AND BUILD_TESTING)
  add_executable(mujoco_check "${_mrc_host_tests}/mujoco_check.c")
  target_compile_options(mujoco_check PRIVATE ${MRC_WARNINGS})
  target_link_libraries(mujoco_check PRIVATE ${MRC_LIBM})
  foreach(_check host_vs_library coupling_order base_model bad_arguments)
    add_test(NAME mujoco_${_check} COMMAND mujoco_check ${_check} "${_mrc_mujoco_exe}")
    set_tests_properties(mujoco_${_check} PROPERTIES SKIP_RETURN_CODE 77 LABELS hosts)
  endforeach()
endif()
