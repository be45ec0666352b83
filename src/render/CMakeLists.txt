# Rendering: the narrow renderer interface, the CPU reference renderer and the
# OpenGL 4.5 ray caster (headless through EGL, or in the GUI's context).
find_package(PkgConfig REQUIRED)
pkg_check_modules(EPOXY REQUIRED IMPORTED_TARGET epoxy)

# Shaders are .glsl files compiled into the binary: each becomes a string in
# a generated source file, regenerated when a shader changes.
set(shader_files
  ${CMAKE_CURRENT_SOURCE_DIR}/shared/RayMath.glsl
  ${CMAKE_CURRENT_SOURCE_DIR}/gl/shaders/raycast.comp
  ${CMAKE_CURRENT_SOURCE_DIR}/gl/shaders/blend.comp
  ${CMAKE_CURRENT_SOURCE_DIR}/gl/shaders/compose.comp
  ${CMAKE_CURRENT_SOURCE_DIR}/gl/shaders/mesh.vert
  ${CMAKE_CURRENT_SOURCE_DIR}/gl/shaders/mesh.frag
)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${shader_files})
set(shader_cpp "namespace fluxel::shaders {\n")
foreach(file ${shader_files})
  get_filename_component(name ${file} NAME)
  string(MAKE_C_IDENTIFIER ${name} id)
  file(READ ${file} text)
  string(APPEND shader_cpp "extern const char* const ${id} = R\"glsl(${text})glsl\";\n")
endforeach()
string(APPEND shader_cpp "}  // namespace fluxel::shaders\n")
file(CONFIGURE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/ShaderSources.cpp CONTENT "${shader_cpp}" @ONLY)

add_library(fluxel_render
  PassPlan.cpp
  MaskedVolumes.cpp
  RayGeometry.cpp
  MeshScene.cpp
  Overlays.cpp
  DefaultSettings.cpp
  BlockRanges.cpp
  CpuRenderer.cpp
  RenderEngine.cpp
  cpu/MarchVolume.cpp
  cpu/CpuRayCaster.cpp
  cpu/RayMarch.cpp
  cpu/MeshRaster.cpp
  gl/GlContext.cpp
  gl/GlProgram.cpp
  gl/VolumeBricks.cpp
  gl/GlRenderer.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/ShaderSources.cpp
)
target_include_directories(fluxel_render PUBLIC ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(fluxel_render PUBLIC fluxel_core fluxel_process PRIVATE PkgConfig::EPOXY
                                    Threads::Threads)
fluxel_target_options(fluxel_render)

# The CPU ray caster's eight-float vectors never cross a function boundary
# (see cpu/Simd4.h): GCC's note on their ABI without AVX does not apply.
set_source_files_properties(cpu/CpuRayCaster.cpp cpu/RayMarch.cpp PROPERTIES COMPILE_OPTIONS -Wno-psabi)
