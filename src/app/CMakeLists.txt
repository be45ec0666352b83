# The desktop viewer (Qt 6 Widgets): everything but main() is a library so
# the GUI tests drive the real widgets.
find_package(Qt6 REQUIRED COMPONENTS Widgets OpenGLWidgets)
set(CMAKE_AUTOMOC ON)
add_library(fluxel_app
  Session.cpp
  SessionData.cpp
  SessionDetail.cpp
  SessionMeshes.cpp
  SessionRegions.cpp
  SessionMovie.cpp
  TimeBar.cpp
  MoviePanel.cpp
  RenderView.cpp
  MeshDrag.cpp
  SliceView.cpp
  SettingsForm.cpp
  MainWindow.cpp
  MainWindowPanels.cpp
  MainWindowDialogs.cpp
  MainWindowMovie.cpp
  HistogramPanel.cpp
  LayerOrderEditor.cpp
  ViewerDefaults.cpp
)
target_include_directories(fluxel_app PUBLIC ${CMAKE_SOURCE_DIR}/src)
target_compile_definitions(fluxel_app PRIVATE FLUXEL_VERSION="${PROJECT_VERSION}")
# The user guide, shown by Help > User Guide.
qt_add_resources(fluxel_app "docs" PREFIX "/docs" BASE ${CMAKE_SOURCE_DIR}/docs FILES
  ${CMAKE_SOURCE_DIR}/docs/user-guide.md ${CMAKE_SOURCE_DIR}/docs/images/viewer.png
  ${CMAKE_SOURCE_DIR}/docs/images/open-folder-dialog.png ${CMAKE_SOURCE_DIR}/docs/images/open-folder.png
  ${CMAKE_SOURCE_DIR}/docs/images/overlays-and-slices.png ${CMAKE_SOURCE_DIR}/docs/images/viewer-meshes.png)
target_link_libraries(fluxel_app PUBLIC fluxel_scene fluxel_process Qt6::Widgets Qt6::OpenGLWidgets)
fluxel_target_options(fluxel_app)

add_executable(fluxel-viewer main.cpp)
target_link_libraries(fluxel-viewer PRIVATE fluxel_app)
fluxel_target_options(fluxel-viewer)
