# The model: plain C++20 and glm. It links nothing else, so Qt, OpenGL and the
# file-format libraries are not on its include path.
add_library(fluxel_core
  Error.cpp
  Volume.cpp
  LargeBuffer.cpp
  Dataset.cpp
  FrameStream.cpp
  SlabSource.cpp
  VoxelType.cpp
  SettingsSchema.cpp
  Project.cpp
  WorldFrame.cpp
  Mesh.cpp
  Movie.cpp
  BrickSource.cpp
  ProcessInfo.cpp
)
target_include_directories(fluxel_core PUBLIC ${CMAKE_SOURCE_DIR}/src)
find_package(Threads REQUIRED)
target_link_libraries(fluxel_core PUBLIC glm::glm Threads::Threads)
fluxel_target_options(fluxel_core)
fluxel_fuzz_instrument(fluxel_core)
