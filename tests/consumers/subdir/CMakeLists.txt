# A C project that builds mrcrash from its sources with add_subdirectory(), the way to vendor the
# library into another CMake tree. MRCRASH_SOURCE_DIR is the mrcrash checkout. As a subproject
# mrcrash must bring its library targets only: no tests, examples or install rules of its own.
cmake_minimum_required(VERSION 3.16)
project(mrcrash_subdir_consumer LANGUAGES C)
include(CTest)

add_subdirectory("${MRCRASH_SOURCE_DIR}" mrcrash)
foreach(t test_wpm mra_characterize)
  if(TARGET ${t})
    message(FATAL_ERROR "mrcrash as a subproject defined its own target ${t}")
  endif()
endforeach()
if(MRC_INSTALL)
  message(FATAL_ERROR "mrcrash as a subproject enabled its install rules")
endif()

add_executable(consumer consumer.c)
set_target_properties(consumer PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_link_libraries(consumer PRIVATE mrcrash::mrcrash m)
