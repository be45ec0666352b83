// Meshes that assimp reads are read in the helper program fluxel-mesh
// (io/mesh/AssimpProtocol.h): what assimp allocates is bounded by the
// reader's budget and by what a file of its size can need, and damaged glb
// chunks are refused before assimp sees them.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdint>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include "core/Error.h"
#include "io/MeshReader.h"
#include "support/Sanitizers.h"
#include "support/TestSupport.h"

namespace fluxel {
namespace FLUXEL_UNITY_ID {  // this file's own (tests/CMakeLists.txt)

namespace fs = std::filesystem;

void writeFile(const fs::path& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  ASSERT_TRUE(out.good()) << path;
}

void put32(std::string& out, std::uint32_t v) {
  for (int i = 0; i < 4; ++i)
    out.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}

void putFloat(std::string& out, float f) {
  std::uint32_t v = 0;
  std::memcpy(&v, &f, 4);
  put32(out, v);
}

// An OBJ of a strip of 2 × `columns` vertices and its 2 × (`columns` - 1)
// triangles: short lines, each of which assimp turns into a face object of
// its own.
std::string objStrip(int columns) {
  std::string out;
  for (int i = 0; i < columns; ++i) {
    out += "v " + std::to_string(i) + " 0 0\n";
    out += "v " + std::to_string(i) + " 1 0\n";
  }
  for (int i = 0; i + 1 < columns; ++i) {
    const int a = 2 * i + 1, b = a + 1, c = a + 2, d = a + 3;
    out += "f " + std::to_string(a) + " " + std::to_string(c) + " " + std::to_string(b) + "\n";
    out += "f " + std::to_string(b) + " " + std::to_string(c) + " " + std::to_string(d) + "\n";
  }
  return out;
}

// The error reading `path` with `options` gives; fails the test if none.
Error readError(const fs::path& path, const MeshReadOptions& options = {}) {
  try {
    readMeshFile(path, options);
  } catch (const Error& e) {
    return e;
  }
  ADD_FAILURE() << path << " was read";
  return Error(ErrorCode::Corrupt, path, "read");
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// Found by fuzzing: a glb whose JSON chunk declares 4 GiB in 118 bytes,
// which assimp allocated.
TEST(MeshHelper, GlbChunksThatDoNotFitAreRefusedBeforeAssimp) {
  const fs::path dir = test::scratchDir("mesh-helper");
  const Error fuzzed =
      readError(test::sourceDir() / "tests/fixtures/fuzz/mesh_surf/assimp-allocates-4gib");
  EXPECT_EQ(fuzzed.code(), ErrorCode::Corrupt) << fuzzed.what();
  EXPECT_TRUE(contains(fuzzed.what(), "declares 0 bytes, too few for a header and a chunk"))
      << fuzzed.what();

  std::string glb = "glTF";
  put32(glb, 2);
  put32(glb, 40);           // the whole file
  put32(glb, 0xfc000000u);  // the JSON chunk's length
  put32(glb, 0x4e4f534au);  // "JSON"
  glb.append(20, ' ');
  writeFile(dir / "long_chunk.glb", glb);
  const Error chunk = readError(dir / "long_chunk.glb");
  EXPECT_EQ(chunk.code(), ErrorCode::Truncated) << chunk.what();
  EXPECT_TRUE(contains(chunk.what(), "long_chunk.glb")) << chunk.what();
  EXPECT_TRUE(contains(chunk.what(),
                       "glb chunk 1 at offset 12 declares 4227858432 bytes, but "
                       "20 follow it"))
      << chunk.what();
}

// The reader lets an OBJ take 6 bytes of memory a byte of text. A strip of
// 300,000 triangles is about 10 MiB of text, within that under a 64 MiB
// limit; assimp's structures for it take more, and the helper's
// allocations past the limit fail.
TEST(MeshHelper, WhatAssimpAllocatesIsBoundedByTheMemoryLimit) {
  if (test::kAddressSanitizer || test::kThreadSanitizer)
    GTEST_SKIP() << "the helper sets no address-space limit under a sanitizer";
  const fs::path dir = test::scratchDir("mesh-helper");
  writeFile(dir / "strip.obj", objStrip(150001));
  MeshReadOptions options;
  options.memoryLimit = std::size_t{64} << 20;
  const Error e = readError(dir / "strip.obj", options);
  EXPECT_EQ(e.code(), ErrorCode::TooLarge) << e.what();
  EXPECT_TRUE(contains(e.what(), "strip.obj")) << e.what();
  EXPECT_TRUE(contains(e.what(), "took more than the 64.0 MiB allowed by the memory limit"))
      << e.what();
  // Files opened now take the lowest free descriptors, the one the ended
  // helper's socket had among them. They stay open: the helper that ran
  // out of memory is not also put back in the pool, to be ended again.
  std::vector<int> others;
  for (int i = 0; i < 32; ++i)
    others.push_back(::open("/dev/null", O_RDONLY | O_CLOEXEC));
  // The same file reads with room, by a new helper.
  const MeshFile file = readMeshFile(dir / "strip.obj");
  ASSERT_EQ(file.parts.size(), 1u);
  EXPECT_EQ(file.parts[0].mesh.triangles.size(), 300000u);
  EXPECT_EQ(file.parts[0].mesh.positions.size(), 300002u);
  // Each is still the /dev/null it was (a descriptor closed by mistake is
  // soon taken by another file, such as a new helper's socket).
  struct stat null {};
  ASSERT_EQ(::stat("/dev/null", &null), 0);
  for (const int other : others) {
    struct stat st {};
    EXPECT_TRUE(::fstat(other, &st) == 0 && S_ISCHR(st.st_mode) && st.st_rdev == null.st_rdev)
        << "file descriptor " << other << " was closed";
  }
  for (const int other : others)
    ::close(other);
}

}  // namespace FLUXEL_UNITY_ID
}  // namespace fluxel
