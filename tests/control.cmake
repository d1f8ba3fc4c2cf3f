# test_control runs the closed-loop law of examples/semi_active.c from the header the two share.
if(TARGET test_control)
  target_include_directories(test_control PRIVATE "${PROJECT_SOURCE_DIR}/examples")
endif()
