# test_pulse_record checks the pulse a run records through its private interface
# (src/severity_impl.h), which the shared library does not export: link it to the static library
# and let it see src/. A defect there once made it spin, hence the time limit.
if(TARGET test_pulse_record)
  set_property(TARGET test_pulse_record PROPERTY LINK_LIBRARIES mrcrash_static ${MRC_CMOCKA} ${MRC_LIBM})
  target_include_directories(test_pulse_record PRIVATE "${PROJECT_SOURCE_DIR}/src")
  set_tests_properties(test_pulse_record PROPERTIES TIMEOUT 60)
endif()
