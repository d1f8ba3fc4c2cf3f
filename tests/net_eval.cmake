# test_net_eval checks the network's private evaluator through the run's formulations
# (src/net_run.h), which the shared library does not export: link it to the static library and let
# it see src/.
if(TARGET test_net_eval)
  set_property(TARGET test_net_eval PROPERTY LINK_LIBRARIES mrcrash_static ${MRC_CMOCKA} ${MRC_LIBM})
  target_include_directories(test_net_eval PRIVATE "${PROJECT_SOURCE_DIR}/src")
endif()
