# The batch test runs batches in two threads (a network each): it links the platform's thread
# library on top of what every test program gets.
if(TARGET test_batch)
  set(THREADS_PREFER_PTHREAD_FLAG ON)
  find_package(Threads REQUIRED)
  target_link_libraries(test_batch PRIVATE Threads::Threads)
endif()
