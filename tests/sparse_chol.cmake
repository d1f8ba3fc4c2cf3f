# test_sparse_chol checks the private sparse factorisation (src/sparse_chol.h), which the shared
# library does not export: link it to the static library and let it see src/.
if(TARGET test_sparse_chol)
  set_property(TARGET test_sparse_chol PROPERTY LINK_LIBRARIES mrcrash_static ${MRC_CMOCKA} ${MRC_LIBM})
  target_include_directories(test_sparse_chol PRIVATE "${PROJECT_SOURCE_DIR}/src")
endif()
