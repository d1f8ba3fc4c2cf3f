# ABI guard, export side: the shared library exports exactly the functions the public header
# declares with MRC_API, no more and no fewer (abi/check_exports.cmake compares the header's
# declarations with `nm -D --defined-only`). The layout side, a comparison with the committed
# baseline under docs/abi/, is the abidiff step of .ci/run (.ci/abi check).
if(CMAKE_NM AND NOT WIN32 AND NOT APPLE)
  add_test(NAME abi_exports COMMAND ${CMAKE_COMMAND}
    "-DHEADER=${PROJECT_SOURCE_DIR}/include/mrcrash.h" "-DLIBRARY=$<TARGET_FILE:mrcrash>" "-DNM=${CMAKE_NM}"
    -P "${CMAKE_CURRENT_SOURCE_DIR}/abi/check_exports.cmake")
else()
  message(STATUS "abi_exports: needs nm and an ELF shared library; not registered")
endif()
