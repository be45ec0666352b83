// Fuzz target for a mesh file (FLUXEL_FUZZ_FILE names it: the content
// decides the reader). Only an Error naming the file may come out, and
// every part read passes the mesh checks.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>

#include "core/Mesh.h"
#include "fuzz/FuzzSupport.h"
#include "io/MeshReader.h"

#ifndef FLUXEL_FUZZ_FILE
#error "FLUXEL_FUZZ_FILE names the input file (\"input.obj\")"
#endif

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  fluxel::fuzz::initialize();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::filesystem::path path = fluxel::fuzz::writeInput(data, size, FLUXEL_FUZZ_FILE);
  (void)fluxel::looksLikeMesh(path);  // never throws
  fluxel::fuzz::expectOnlyErrors(
      [&] {
        fluxel::MeshReadOptions options;
        options.memoryLimit = fluxel::fuzz::kMemoryLimit;
        const fluxel::MeshFile file = fluxel::readMeshFile(path, options);
        if (file.parts.empty()) {
          std::fprintf(stderr, "fuzz: a mesh file read with no part\n");
          std::abort();
        }
        for (const fluxel::MeshPart& part : file.parts)
          fluxel::checkMesh(part.mesh, path.string());  // what the reader promises
      },
      path);
  return 0;
}
