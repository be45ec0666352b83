find_package(assimp REQUIRED)

# Readers and writers. The libraries that parse file formats are private to
# this target: nothing above io sees libtiff, teem, pugixml, assimp, FFmpeg, zstd, Blosc
# or jxrlib.
add_library(fluxel_io
  AtomicFile.cpp
  ProjectFile.cpp
  MovieFile.cpp
  SettingsJson.cpp
  UserConfig.cpp
  MemoryBudget.cpp
  PngFile.cpp
  VideoEncoder.cpp
  ReaderRegistry.cpp
  BinaryFile.cpp
  Codecs.cpp
  czi/CziReader.cpp
  czi/JxrDecode.cpp
  lif/LifReader.cpp
  nd2/Nd2Reader.cpp
  zarr/ZarrArray.cpp
  zarr/ZarrReader.cpp
  zarr/ZarrWriter.cpp
  Libraries.cpp
  tiff/TiffFile.cpp
  tiff/TiffStructure.cpp
  tiff/TiffPage.cpp
  tiff/ImageJMetadata.cpp
  tiff/OmeMetadata.cpp
  tiff/LsmMetadata.cpp
  tiff/TiffLayout.cpp
  tiff/TiffReader.cpp
  tiff/PlaneSequenceReader.cpp
  tiff/ImageJWriter.cpp
  nrrd/NrrdReader.cpp
  nrrd/NrrdWriter.cpp
  mesh/MeshReader.cpp
  mesh/SurfReader.cpp
  mesh/MeshWriter.cpp
  HelperProcess.cpp
  mesh/AssimpClient.cpp
)
target_include_directories(fluxel_io PUBLIC ${CMAKE_SOURCE_DIR}/src PRIVATE ${TEEM_INCLUDE_DIR})
target_link_libraries(fluxel_io PUBLIC fluxel_core nlohmann_json::nlohmann_json
                                PRIVATE TIFF::TIFF pugixml::pugixml ${TEEM_LIBRARY} ZLIB::ZLIB PNG::PNG
                                        assimp::assimp PkgConfig::FFMPEG PkgConfig::ZSTD PkgConfig::BLOSC
                                        Threads::Threads)
fluxel_target_options(fluxel_io)
# Compiled six files at a time (most include nlohmann/json), which halves
# the library's build; the readers whose helpers share names with another's
# stay apart.
set_target_properties(fluxel_io PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 6)
set_source_files_properties(nd2/Nd2Reader.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)

# JPEG-XR is decoded in a helper program of its own (czi/JxrDecode.h):
# jxrlib crashes on some damaged streams, and a crash there must not take
# the viewer with it. Readers find it beside the running program, or where
# this build made it; it is built with the library that starts it.
add_executable(fluxel-jxr czi/JxrHelper.cpp czi/JxrCodec.cpp BinaryFile.cpp)
target_include_directories(fluxel-jxr PRIVATE ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(fluxel-jxr PRIVATE fluxel_core PkgConfig::JXR)
fluxel_target_options(fluxel-jxr)
add_dependencies(fluxel_io fluxel-jxr)
target_compile_definitions(fluxel_io PRIVATE FLUXEL_JXR_HELPER_BUILT="$<TARGET_FILE:fluxel-jxr>")

# Meshes that assimp reads are read in a helper program as well
# (mesh/AssimpProtocol.h): assimp allocates what damaged headers claim, and
# reads and writes out of bounds on some damaged files.
add_executable(fluxel-mesh mesh/AssimpHelper.cpp)
target_include_directories(fluxel-mesh PRIVATE ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(fluxel-mesh PRIVATE fluxel_core assimp::assimp)
fluxel_target_options(fluxel-mesh)
add_dependencies(fluxel_io fluxel-mesh)
target_compile_definitions(fluxel_io PRIVATE FLUXEL_MESH_HELPER_BUILT="$<TARGET_FILE:fluxel-mesh>")
fluxel_fuzz_instrument(fluxel_io)
