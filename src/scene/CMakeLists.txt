# A project with its data loaded, and how its views become frames: shared by
# the CLI and the viewer, above io and render.
add_library(fluxel_scene
  ProjectScene.cpp
  TimePoints.cpp
  Regions.cpp
  Movie.cpp
  Pyramid.cpp
  FinestSample.cpp
  BrickCache.cpp
  BrickView.cpp
  ViewDetail.cpp
  MovieRender.cpp
)
target_include_directories(fluxel_scene PUBLIC ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(fluxel_scene PUBLIC fluxel_core fluxel_io fluxel_process fluxel_render)
fluxel_target_options(fluxel_scene)
