# The thread-safety test is the one program that uses threads: it links the platform's thread
# library on top of what every test program gets. .ci/run also builds it alone under
# ThreadSanitizer (-DMRC_SANITIZE=thread) and runs it there.
if(TARGET test_threads)
  set(THREADS_PREFER_PTHREAD_FLAG ON)
  find_package(Threads REQUIRED)
  target_link_libraries(test_threads PRIVATE Threads::Threads)
endif()
