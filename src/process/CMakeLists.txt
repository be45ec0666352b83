# CPU algorithms on volumes, parallel over cores.
add_library(fluxel_process
  SampleGenerator.cpp
  SampleAnatomy.cpp
  SampleFibres.cpp
  SampleRaster.cpp
  Task.cpp
  MedianFilter.cpp
  Gradient.cpp
  Histogram.cpp
  AutoLevels.cpp
  HistogramImage.cpp
  Resample.cpp
  Downsample.cpp
  MeshInsideTest.cpp
  Voxelize.cpp
  VoxelizeCaps.cpp
  Isosurface.cpp
  IsosurfaceCases.cpp
  MeshSmoothing.cpp
  MeshDecimation.cpp
)
target_include_directories(fluxel_process PUBLIC ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(fluxel_process PUBLIC fluxel_core PRIVATE Threads::Threads)
fluxel_target_options(fluxel_process)
# Generated data must be the same bytes from every build: no fusing of a * b + c
# into one FMA, which rounds differently (C++ compilers fuse by default where
# the target has FMA, e.g. with -march=native or on ARM).
target_compile_options(fluxel_process PRIVATE -ffp-contract=off)
# Marching cubes: the inner loops over rows of inside flags (thresholding,
# the cube cases of eight cubes at once) gain from -O3's vectorization.
set_source_files_properties(Isosurface.cpp PROPERTIES COMPILE_OPTIONS -O3)
