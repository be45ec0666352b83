add_executable(fluxel
  main.cpp
  InfoCommand.cpp
  SampleCommand.cpp
  ConvertCommand.cpp
  PyramidOutput.cpp
  BenchCommand.cpp
  ProcessCommand.cpp
  HistogramCommand.cpp
  Parsing.cpp
  RenderSetup.cpp
  Progress.cpp
  RenderCommand.cpp
  MovieCommand.cpp
  PlayBenchCommand.cpp
  SettingsCommand.cpp
  BenchRenderCommand.cpp
  ApplyCommand.cpp
  RegionsCommand.cpp
  PresetCommand.cpp
  SurfaceCommand.cpp
  MaskCommand.cpp
)
target_include_directories(fluxel PRIVATE ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(fluxel PRIVATE fluxel_io fluxel_process fluxel_render fluxel_scene nlohmann_json::nlohmann_json CLI11::CLI11)
fluxel_target_options(fluxel)
# CLI11 is header-only: each file that includes it compiles its ~100 KB of
# code again (about 17 s each at -O2). Compiled in batches of five files,
# the command takes a quarter of the time to build; the files keep their
# own names apart (no two define the same name in an unnamed namespace).
set_target_properties(fluxel PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 5)
