# test_ode also checks the private dense-output functions that the crash-run layer uses (ode_impl.h),
# which the shared library does not export: link it to the static library and let it see src/.
if(TARGET test_ode)
  set_property(TARGET test_ode PROPERTY LINK_LIBRARIES mrcrash_static ${MRC_CMOCKA} ${MRC_LIBM})
  target_include_directories(test_ode PRIVATE "${PROJECT_SOURCE_DIR}/src")
endif()
