# CPU algorithms on volumes, parallel over cores.
add_library(fluxel_process
  SampleGenerator.cpp
)
target_include_directories(fluxel_process PUBLIC ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(fluxel_process PUBLIC fluxel_core PRIVATE Threads::Threads)
fluxel_target_options(fluxel_process)
