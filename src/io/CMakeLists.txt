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
  lif/LifReader.cpp
  nd2/Nd2Reader.cpp
  zarr/ZarrArray.cpp
  zarr/ZarrReader.cpp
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
)
target_include_directories(fluxel_io PUBLIC ${CMAKE_SOURCE_DIR}/src PRIVATE ${TEEM_INCLUDE_DIR})
target_link_libraries(fluxel_io PUBLIC fluxel_core nlohmann_json::nlohmann_json
                                PRIVATE TIFF::TIFF pugixml::pugixml ${TEEM_LIBRARY} ZLIB::ZLIB PNG::PNG
                                        assimp::assimp PkgConfig::FFMPEG PkgConfig::ZSTD PkgConfig::BLOSC
                                        PkgConfig::JXR Threads::Threads)
fluxel_target_options(fluxel_io)
fluxel_fuzz_instrument(fluxel_io)
