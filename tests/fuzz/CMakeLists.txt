# libFuzzer targets, one per parser (FLUXEL_FUZZ, clang, with the sanitizers):
# ./dev fuzz runs them for a while; ctest runs each over its seeds (made from
# the test fixtures by make_seeds.py) and its regression files
# (tests/fixtures/fuzz/<target>: inputs that once failed), once.
add_library(fluxel_fuzz_support STATIC FuzzSupport.cpp)
target_include_directories(fluxel_fuzz_support PUBLIC ${CMAKE_SOURCE_DIR}/src
                                                      ${CMAKE_SOURCE_DIR}/tests)
target_link_libraries(fluxel_fuzz_support PUBLIC fluxel_io)
fluxel_target_options(fluxel_fuzz_support)
fluxel_fuzz_instrument(fluxel_fuzz_support)

set(FLUXEL_FUZZ_SEEDS ${CMAKE_BINARY_DIR}/fuzz/seeds)
add_test(NAME fuzz.seeds
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/make_seeds.py ${FLUXEL_FUZZ_SEEDS}
                 ${FLUXEL_SHARED_DATA})
set_tests_properties(fuzz.seeds PROPERTIES FIXTURES_SETUP fuzz_seeds LABELS fuzz)

# fluxel_fuzz_target(NAME SOURCE DEFINITIONS... [LIBS libs...])
function(fluxel_fuzz_target name source)
  cmake_parse_arguments(ARG "" "" "DEFINES;LIBS" ${ARGN})
  set(target fuzz_${name})
  add_executable(${target} ${source})
  target_compile_definitions(${target} PRIVATE ${ARG_DEFINES})
  target_link_libraries(${target} PRIVATE fluxel_fuzz_support ${ARG_LIBS})
  fluxel_target_options(${target})
  fluxel_fuzz_instrument(${target})
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  set(inputs ${FLUXEL_FUZZ_SEEDS}/${name})
  set(regressions ${CMAKE_SOURCE_DIR}/tests/fixtures/fuzz/${name})
  if(EXISTS ${regressions})
    list(APPEND inputs ${regressions})
  endif()
  add_test(NAME fuzz.${name}
           COMMAND ${CMAKE_SOURCE_DIR}/tests/fuzz/run_corpus.sh $<TARGET_FILE:${target}> ${inputs})
  set_tests_properties(fuzz.${name} PROPERTIES FIXTURES_REQUIRED fuzz_seeds LABELS fuzz
                       ENVIRONMENT "FLUXEL_FUZZ_SCRATCH=${CMAKE_BINARY_DIR}/fuzz/scratch")
  set_property(GLOBAL APPEND PROPERTY FLUXEL_FUZZ_TARGETS ${name})
endfunction()

fluxel_fuzz_target(tiff fuzz_reader.cpp DEFINES FLUXEL_FUZZ_FILE="input.tif")
fluxel_fuzz_target(nrrd fuzz_reader.cpp DEFINES FLUXEL_FUZZ_FILE="input.nrrd")
fluxel_fuzz_target(czi fuzz_reader.cpp DEFINES FLUXEL_FUZZ_FILE="input.czi")
fluxel_fuzz_target(lif fuzz_reader.cpp DEFINES FLUXEL_FUZZ_FILE="input.lif")
fluxel_fuzz_target(nd2 fuzz_reader.cpp DEFINES FLUXEL_FUZZ_FILE="input.nd2")
fluxel_fuzz_target(nhdr fuzz_folder.cpp DEFINES FLUXEL_FUZZ_ROOT="nrrd"
                   FLUXEL_FUZZ_OPEN="volume.nhdr")
fluxel_fuzz_target(planes fuzz_folder.cpp DEFINES FLUXEL_FUZZ_ROOT="planes" FLUXEL_FUZZ_OPEN=".")
fluxel_fuzz_target(zarr fuzz_folder.cpp DEFINES FLUXEL_FUZZ_ROOT="image.ome.zarr"
                   FLUXEL_FUZZ_OPEN=".")
fluxel_fuzz_target(mesh_obj fuzz_mesh.cpp DEFINES FLUXEL_FUZZ_FILE="input.obj")
fluxel_fuzz_target(mesh_ply fuzz_mesh.cpp DEFINES FLUXEL_FUZZ_FILE="input.ply")
fluxel_fuzz_target(mesh_stl fuzz_mesh.cpp DEFINES FLUXEL_FUZZ_FILE="input.stl")
fluxel_fuzz_target(mesh_surf fuzz_mesh.cpp DEFINES FLUXEL_FUZZ_FILE="input.surf")
fluxel_fuzz_target(project fuzz_project.cpp LIBS fluxel_scene fluxel_render fluxel_process)
fluxel_fuzz_target(movie fuzz_settings.cpp DEFINES FLUXEL_FUZZ_KIND=1)
fluxel_fuzz_target(preset fuzz_settings.cpp DEFINES FLUXEL_FUZZ_KIND=2)
fluxel_fuzz_target(defaults fuzz_settings.cpp DEFINES FLUXEL_FUZZ_KIND=3)

# The list ./dev fuzz runs.
get_property(names GLOBAL PROPERTY FLUXEL_FUZZ_TARGETS)
list(JOIN names "\n" lines)
file(WRITE ${CMAKE_BINARY_DIR}/fuzz/targets.txt "${lines}\n")
