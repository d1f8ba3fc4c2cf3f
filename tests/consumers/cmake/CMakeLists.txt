# A C++17 project outside the mrcrash tree that finds an installed mrcrash through its CMake
# package and links the program twice: to mrcrash::mrcrash (shared) and mrcrash::mrcrash_static.
# MRC_REQUEST lets the consumer test ask for other versions to check the package's
# SameMajorVersion rule.
cmake_minimum_required(VERSION 3.16)
project(mrcrash_cxx_consumer LANGUAGES CXX)

set(MRC_REQUEST 1 CACHE STRING "version asked of find_package(mrcrash)")
find_package(mrcrash ${MRC_REQUEST} CONFIG REQUIRED)

foreach(variant shared static)
  add_executable(consumer_${variant} consumer.cpp)
  set_target_properties(consumer_${variant} PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON CXX_EXTENSIONS OFF)
  if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    target_compile_options(consumer_${variant} PRIVATE -Wall -Wextra -Wpedantic -Werror)
  endif()
endforeach()
target_link_libraries(consumer_shared PRIVATE mrcrash::mrcrash)
target_link_libraries(consumer_static PRIVATE mrcrash::mrcrash_static)
