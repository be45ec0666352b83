include(GoogleTest)

add_library(fluxel_test_support STATIC support/TestSupport.cpp)
target_include_directories(fluxel_test_support PUBLIC ${CMAKE_SOURCE_DIR}/src ${CMAKE_SOURCE_DIR}/tests)
target_link_libraries(fluxel_test_support PUBLIC fluxel_core GTest::gtest)
target_compile_definitions(fluxel_test_support PRIVATE
  FLUXEL_SHARED_DATA="${FLUXEL_SHARED_DATA}"
  FLUXEL_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  FLUXEL_TEST_OUTPUT="${CMAKE_BINARY_DIR}/test-output"
  FLUXEL_BINARY="$<TARGET_FILE:fluxel>")
fluxel_target_options(fluxel_test_support)

# One test executable per layer; every .cpp in the layer's folder belongs to it.
function(fluxel_layer_tests layer)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${layer}/*.cpp)
  add_executable(fluxel_${layer}_tests ${sources})
  # Compiled a few files at a time (each includes GoogleTest and much of the
  # project). A file's helpers live in namespace FLUXEL_UNITY_ID, a name
  # CMake makes unique per file, where they would be in an anonymous one:
  # files batched together do not see each other's.
  set_target_properties(fluxel_${layer}_tests PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 6
                        UNITY_BUILD_UNIQUE_ID FLUXEL_UNITY_ID)
  target_link_libraries(fluxel_${layer}_tests PRIVATE fluxel_test_support GTest::gtest_main ${ARGN})
  fluxel_target_options(fluxel_${layer}_tests)
  gtest_discover_tests(fluxel_${layer}_tests DISCOVERY_TIMEOUT 60
                       PROPERTIES LABELS ${layer})
endfunction()

fluxel_layer_tests(core fluxel_core)
fluxel_layer_tests(io fluxel_io fluxel_process nlohmann_json::nlohmann_json)
fluxel_layer_tests(process fluxel_process)
fluxel_layer_tests(render fluxel_render fluxel_io)
fluxel_layer_tests(scene fluxel_scene nlohmann_json::nlohmann_json)
target_sources(fluxel_scene_tests PRIVATE render/ImageCompare.cpp)
fluxel_layer_tests(cli fluxel_io fluxel_process fluxel_render nlohmann_json::nlohmann_json)
target_sources(fluxel_cli_tests PRIVATE render/ImageCompare.cpp)
add_dependencies(fluxel_cli_tests fluxel)
add_dependencies(fluxel_io_tests fluxel)  # the memory tests run it under ulimit

# The model layer must not reach Qt, OpenGL or file-format libraries.
add_test(NAME layering.core_includes_nothing_above
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_layering.sh ${CMAKE_SOURCE_DIR}/src)

# The viewer through its real widgets (Qt Test), under a virtual X server.
find_package(Qt6 REQUIRED COMPONENTS Test)
add_executable(fluxel_app_tests app/test_viewer.cpp app/test_viewer_meshes.cpp
               app/test_viewer_regions.cpp app/test_viewer_movie.cpp app/test_viewer_robust.cpp
               app/test_viewer_pyramid.cpp
               render/ImageCompare.cpp)
set_target_properties(fluxel_app_tests PROPERTIES AUTOMOC ON)
target_link_libraries(fluxel_app_tests PRIVATE fluxel_app fluxel_test_support Qt6::Test)
fluxel_target_options(fluxel_app_tests)
add_dependencies(fluxel_app_tests fluxel fluxel-viewer)
target_compile_definitions(fluxel_app_tests PRIVATE
  FLUXEL_VIEWER_BINARY="$<TARGET_FILE:fluxel-viewer>")
# One test per viewer test class, so that ctest runs them side by side, each
# with its own X server and user configuration folder. Qt and Mesa keep
# allocations until exit; leaks of ours are caught by the other suites,
# which run without them.
# Each looks for a free display from its own number up, so that two starting
# together do not take the same one.
# The robustness suite's soak runs 600 interactions here (200 sanitized,
# which is slower), about two minutes; the long run is ./dev soak (10,000).
# Qt Test stops a test function after 5 minutes unless told otherwise.
if(FLUXEL_SANITIZE OR FLUXEL_SANITIZE_THREAD)
  set(soak_interactions 200)
else()
  set(soak_interactions 600)
endif()
foreach(suite viewer meshes regions movies robust pyramids)
  set(class ViewerTest)
  set(display 90)
  if(suite STREQUAL "meshes")
    set(class MeshViewerTest)
    set(display 110)
  elseif(suite STREQUAL "regions")
    set(class RegionViewerTest)
    set(display 130)
  elseif(suite STREQUAL "movies")
    set(class MovieViewerTest)
    set(display 150)
  elseif(suite STREQUAL "robust")
    set(class RobustViewerTest)
    set(display 170)
  elseif(suite STREQUAL "pyramids")
    set(class PyramidViewerTest)
    set(display 190)
  endif()
  set(extra "")
  if(suite STREQUAL "robust")
    set(extra ";FLUXEL_SOAK_INTERACTIONS=${soak_interactions};QTEST_FUNCTION_TIMEOUT=1400000")
  endif()
  add_test(NAME app.${suite}
           COMMAND xvfb-run -a -n ${display} -s "-screen 0 1600x1000x24" $<TARGET_FILE:fluxel_app_tests>
                   --suite=${class})
  set_tests_properties(app.${suite} PROPERTIES LABELS app TIMEOUT 1500 ENVIRONMENT
    "QT_QPA_PLATFORM=xcb;XDG_CONFIG_HOME=${CMAKE_BINARY_DIR}/test-output/app-config-${suite};ASAN_OPTIONS=detect_leaks=0:abort_on_error=1${extra}")
endforeach()

if(FLUXEL_FUZZ)
  add_subdirectory(fuzz)
endif()
