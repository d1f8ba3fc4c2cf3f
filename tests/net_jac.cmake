# test_net_jac checks the private analytic Jacobian of a network (src/net_jac.h) against central
# differences of its private right-hand side: link it to the static library and let it see src/.
if(TARGET test_net_jac)
  set_property(TARGET test_net_jac PROPERTY LINK_LIBRARIES mrcrash_static ${MRC_CMOCKA} ${MRC_LIBM})
  target_include_directories(test_net_jac PRIVATE "${PROJECT_SOURCE_DIR}/src")
endif()
