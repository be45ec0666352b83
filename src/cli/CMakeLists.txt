add_executable(fluxel
  main.cpp
  InfoCommand.cpp
  SampleCommand.cpp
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
