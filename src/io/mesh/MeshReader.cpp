// Mesh files: the format is recognised from the content; Amira HyperSurfaces are read by
// SurfReader.cpp, everything else by assimp in the helper program fluxel-mesh
// (AssimpHelper.cpp, AssimpProtocol.h).
//
// assimp allocates what a header declares without asking, and reads and writes out of bounds
// on some damaged files. PLY, STL and glb headers are checked here first, against the memory
// budget and against the size of the file, for a clear error; whatever passes is read in the
// helper, whose address space is limited to the budget, and whose crash or silence becomes an
// error naming the file. What the helper sends back is checked again here: every size against
// the budget before it is allocated, every index against the vertices.

#include "io/MeshReader.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include <glm/geometric.hpp>

#include "core/Error.h"
#include "io/MemoryBudget.h"
#include "io/mesh/MeshInternal.h"

namespace fluxel {

namespace fs = std::filesystem;

// ---------------------------------------------------------------------------------------------
// Shared pieces (MeshInternal.h)

namespace meshio {

void Progress::report(double fraction) {
  last_ = std::clamp(fraction, 0.0, 1.0);
  if (!callback_)
    return;
  if (!callback_(std::clamp(fraction, 0.0, 1.0))) {
    cancelled_ = true;
    throw Error(ErrorCode::Cancelled, path_, "cancelled");
  }
}

bool Progress::reportNoThrow(double fraction) noexcept {
  if (cancelled_)
    return false;
  last_ = std::clamp(fraction, 0.0, 1.0);
  if (!callback_)
    return true;
  try {
    if (!callback_(std::clamp(fraction, 0.0, 1.0)))
      cancelled_ = true;
  } catch (...) {
    thrown_ = std::current_exception();
    cancelled_ = true;
  }
  return !cancelled_;
}

void Progress::throwIfCancelled() const {
  if (thrown_)
    std::rethrow_exception(thrown_);
  if (cancelled_)
    throw Error(ErrorCode::Cancelled, path_, "cancelled");
}

std::size_t checkedMeshBytes(const fs::path& file, std::uint64_t count, std::size_t bytesEach,
                             std::string_view what, const MeshReadOptions& options) {
  return checkedItemBytes(file, count, bytesEach, what, options.memoryLimit);
}

}  // namespace meshio

namespace {

// ---------------------------------------------------------------------------------------------
// Recognising the format

enum class Format { Unknown, Surf, Obj, Ply, Stl, Gltf, Glb };

constexpr std::size_t kProbeBytes = 4096;

bool startsWith(std::string_view text, std::string_view prefix) {
  return text.substr(0, prefix.size()) == prefix;
}

std::string lower(std::string_view text) {
  std::string out(text);
  std::transform(out.begin(), out.end(), out.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return out;
}

std::uint32_t littleEndian32(std::string_view data, std::size_t at) {
  const auto* p = reinterpret_cast<const unsigned char*>(data.data() + at);
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}

std::string_view trimLeft(std::string_view s) {
  const std::size_t at = s.find_first_not_of(" \t\r\f\v");
  return at == std::string_view::npos ? std::string_view() : s.substr(at);
}

// Every line of the head (but a cut last one) is blank, a comment or starts with a keyword
// of the OBJ format, and there is at least one such keyword.
bool looksLikeObj(std::string_view head, bool whole) {
  if (head.find('\0') != std::string_view::npos)
    return false;
  if (!whole) {
    const std::size_t lastNewline = head.rfind('\n');
    if (lastNewline == std::string_view::npos)
      return false;
    head = head.substr(0, lastNewline);
  }
  static constexpr std::array<std::string_view, 30> keys = {
      "v",     "vt",     "vn",     "vp",     "f",      "l",      "p",   "o",    "g",    "s",
      "mg",    "mtllib", "usemtl", "usemap", "maplib", "cstype", "deg", "bmat", "step", "curv",
      "curv2", "surf",   "parm",   "trim",   "hole",   "scrv",   "sp",  "end",  "lod",  "call"};
  int known = 0;
  while (!head.empty()) {
    const std::size_t eol = std::min(head.find('\n'), head.size());
    const std::string_view line = trimLeft(head.substr(0, eol));
    head.remove_prefix(std::min(eol + 1, head.size()));
    if (line.empty() || line.front() == '#')
      continue;
    const std::string_view word = line.substr(0, line.find_first_of(" \t\r"));
    if (std::find(keys.begin(), keys.end(), word) == keys.end())
      return false;
    ++known;
  }
  return known > 0;
}

bool isBinaryStlSize(std::string_view head, std::uintmax_t fileSize) {
  if (fileSize < 84 || head.size() < 84)
    return false;
  return 84 + 50 * static_cast<std::uintmax_t>(littleEndian32(head, 80)) == fileSize;
}

bool isAsciiStl(std::string_view head) {
  const std::string start = lower(trimLeft(head).substr(0, 5));
  if (start != "solid")
    return false;
  const std::string text = lower(head);
  return text.find("facet") != std::string::npos || text.find("endsolid") != std::string::npos;
}

// `head`: the first bytes of the file (up to kProbeBytes, or all of it).
Format probeFormat(std::string_view head, std::uintmax_t fileSize, const fs::path& path) {
  if (startsWith(head, "# HyperSurface"))
    return Format::Surf;
  if (startsWith(head, "ply\n") || startsWith(head, "ply\r\n"))
    return Format::Ply;
  if (startsWith(head, "glTF") && head.size() >= 12)
    return Format::Glb;
  std::string_view text = head;
  if (startsWith(text, "\xEF\xBB\xBF"))
    text.remove_prefix(3);
  text = trimLeft(text);
  while (!text.empty() && text.front() == '\n')
    text = trimLeft(text.substr(1));
  if (startsWith(text, "{") && head.find("\"asset\"") != std::string_view::npos)
    return Format::Gltf;
  // A binary STL may start with "solid" too; its size then tells.
  if (isBinaryStlSize(head, fileSize))
    return Format::Stl;
  if (isAsciiStl(head))
    return Format::Stl;
  if (looksLikeObj(head, head.size() >= fileSize))
    return Format::Obj;
  // Binary STL has no magic: a file named .stl that is not text is taken for one, so that a
  // cut one is reported as truncated rather than as unknown.
  if (lower(path.extension().string()) == ".stl" && fileSize >= 84 &&
      head.find('\0') != std::string_view::npos)
    return Format::Stl;
  return Format::Unknown;
}

const char* formatName(Format f) {
  switch (f) {
    case Format::Surf:
      return "amira-surf";
    case Format::Obj:
      return "obj";
    case Format::Ply:
      return "ply";
    case Format::Stl:
      return "stl";
    case Format::Gltf:
    case Format::Glb:
      return "gltf";
    case Format::Unknown:
      break;
  }
  return "unknown";
}

const char* formatLabel(Format f) {
  switch (f) {
    case Format::Surf:
      return "Amira HyperSurface";
    case Format::Obj:
      return "Wavefront OBJ";
    case Format::Ply:
      return "PLY";
    case Format::Stl:
      return "STL";
    case Format::Gltf:
      return "glTF";
    case Format::Glb:
      return "glb";
    case Format::Unknown:
      break;
  }
  return "mesh";
}

std::string describeUnknown(std::string_view head) {
  const std::string known =
      "mesh files are Wavefront OBJ, PLY, STL, glTF/glb or Amira HyperSurface (.surf)";
  if (startsWith(head, "# AmiraMesh") || startsWith(head, "# Avizo"))
    return "this is an AmiraMesh data file (a volume or point data), not a surface; " + known;
  return "the content is not a mesh format this reader knows; " + known;
}

// ---------------------------------------------------------------------------------------------
// Header checks before assimp allocates

// Bytes of memory per declared item while assimp imports and we copy (rough upper bounds:
// assimp's arrays, the welded copy, and ours).
constexpr std::size_t kBytesPerVertex = 96;
constexpr std::size_t kBytesPerFace = 64;
constexpr std::size_t kBytesPerStlTriangle = 3 * kBytesPerVertex + kBytesPerFace;
constexpr std::size_t kTextBytesFactor = 6;  // OBJ, ASCII STL, glTF: memory per byte of file

std::uint64_t plyTypeSize(std::string_view type) {
  if (type == "char" || type == "uchar" || type == "int8" || type == "uint8")
    return 1;
  if (type == "short" || type == "ushort" || type == "int16" || type == "uint16")
    return 2;
  if (type == "int" || type == "uint" || type == "int32" || type == "uint32" || type == "float" ||
      type == "float32")
    return 4;
  if (type == "double" || type == "float64")
    return 8;
  return 0;
}

std::vector<std::string_view> words(std::string_view line) {
  std::vector<std::string_view> out;
  while (true) {
    line = trimLeft(line);
    if (line.empty())
      break;
    const std::size_t end = std::min(line.find_first_of(" \t\r"), line.size());
    out.push_back(line.substr(0, end));
    line.remove_prefix(end);
  }
  return out;
}

void checkPlyHeader(const fs::path& path, std::string_view content,
                    const MeshReadOptions& options) {
  struct Element {
    std::string name;
    std::uint64_t count = 0;
    std::uint64_t minBytes = 0;  // per item
  };
  std::vector<Element> elements;
  bool ascii = false, formatSeen = false;
  std::size_t pos = 0, headerEnd = 0;
  for (int lineNo = 1;; ++lineNo) {
    if (pos >= content.size() || pos > (1u << 20)) {
      throw Error(ErrorCode::Truncated, path, "the PLY header has no end_header line");
    }
    const std::size_t eol = std::min(content.find('\n', pos), content.size());
    const std::vector<std::string_view> w = words(content.substr(pos, eol - pos));
    pos = eol + 1;
    const std::string where = "PLY header line " + std::to_string(lineNo) + ": ";
    if (w.empty() || w[0] == "comment" || w[0] == "obj_info" || w[0] == "ply")
      continue;
    if (w[0] == "end_header") {
      headerEnd = std::min(pos, content.size());
      break;
    }
    if (w[0] == "format") {
      if (w.size() < 2 ||
          (w[1] != "ascii" && w[1] != "binary_little_endian" && w[1] != "binary_big_endian")) {
        throw Error(ErrorCode::Unsupported, path,
                    where + "unknown format \"" + std::string(w.size() > 1 ? w[1] : "") + "\"");
      }
      ascii = w[1] == "ascii";
      formatSeen = true;
    } else if (w[0] == "element") {
      std::uint64_t count = 0;
      const auto r = w.size() >= 3 ? std::from_chars(w[2].data(), w[2].data() + w[2].size(), count)
                                   : std::from_chars_result{nullptr, std::errc::invalid_argument};
      if (r.ec != std::errc() || r.ptr != w[2].data() + w[2].size()) {
        throw Error(ErrorCode::Corrupt, path, where + "an element without a valid count");
      }
      elements.push_back({std::string(w[1]), count, 0});
    } else if (w[0] == "property") {
      if (elements.empty())
        throw Error(ErrorCode::Corrupt, path, where + "a property before any element");
      Element& e = elements.back();
      if (w.size() >= 5 && w[1] == "list") {
        const std::uint64_t countSize = plyTypeSize(w[2]), itemSize = plyTypeSize(w[3]);
        if (!countSize || !itemSize)
          throw Error(ErrorCode::Corrupt, path, where + "a list property of unknown type");
        // A face lists at least three corners.
        const bool corners =
            e.name == "face" && (w[4] == "vertex_indices" || w[4] == "vertex_index");
        e.minBytes += ascii ? 2 + (corners ? 6 : 0) : countSize + (corners ? 3 * itemSize : 0);
      } else if (w.size() >= 3) {
        const std::uint64_t size = plyTypeSize(w[1]);
        if (!size)
          throw Error(ErrorCode::Corrupt, path, where + "a property of unknown type");
        e.minBytes += ascii ? 2 : size;
      } else {
        throw Error(ErrorCode::Corrupt, path, where + "a property without type and name");
      }
    }
  }
  if (!formatSeen)
    throw Error(ErrorCode::Corrupt, path, "the PLY header has no format line");
  std::uint64_t vertices = 0, faces = 0;
  for (const Element& e : elements) {
    if (e.name == "vertex")
      vertices = e.count;
    if (e.name == "face")
      faces = e.count;
  }
  const std::size_t a = meshio::checkedMeshBytes(
      path, vertices, kBytesPerVertex,
      "the " + std::to_string(vertices) + " vertices the PLY header declares", options);
  const std::size_t b = meshio::checkedMeshBytes(
      path, faces, kBytesPerFace, "the " + std::to_string(faces) + " faces the PLY header declares",
      options);
  meshio::checkedMeshBytes(path, a + b, 1, "the vertices and faces the PLY header declares",
                           options);
  if (vertices > std::numeric_limits<std::uint32_t>::max()) {
    throw Error(ErrorCode::TooLarge, path,
                std::to_string(vertices) + " vertices are more than 32-bit indices can address");
  }
  // The least the declared elements take in the file.
  std::uint64_t needed = headerEnd;
  for (const Element& e : elements) {
    if (e.minBytes && e.count > (std::numeric_limits<std::uint64_t>::max() - needed) / e.minBytes) {
      throw Error(ErrorCode::TooLarge, path,
                  "the PLY header declares " + std::to_string(e.count) + " " + e.name +
                      " elements, which no file can hold");
    }
    needed += e.count * e.minBytes;
  }
  if (needed > content.size()) {
    throw Error(ErrorCode::Truncated, path,
                "the file holds " + std::to_string(content.size()) + " bytes, but its PLY header " +
                    "declares " + std::to_string(vertices) + " vertices and " +
                    std::to_string(faces) + " faces, which take at least " +
                    std::to_string(needed) + " bytes");
  }
}

void checkBinaryStl(const fs::path& path, std::string_view content,
                    const MeshReadOptions& options) {
  if (content.size() < 84) {
    throw Error(ErrorCode::Truncated, path,
                "the file holds " + std::to_string(content.size()) +
                    " bytes, less than the 84 of a binary STL header");
  }
  const std::uint64_t triangles = littleEndian32(content, 80);
  meshio::checkedMeshBytes(
      path, triangles, kBytesPerStlTriangle,
      "the " + std::to_string(triangles) + " triangles the STL header declares", options);
  const std::uint64_t needed = 84 + 50 * triangles;
  if (needed > content.size()) {
    throw Error(ErrorCode::Truncated, path,
                "the file holds " + std::to_string(content.size()) + " bytes, but its " +
                    std::to_string(triangles) + " triangles take " + std::to_string(needed));
  }
}

// A glb: a 12-byte header (magic, version, total length), then chunks of a
// length, a type and that many bytes. assimp allocates what a chunk's
// length says before reading it.
void checkGlb(const fs::path& path, std::string_view content) {
  if (content.size() < 12) {
    throw Error(ErrorCode::Truncated, path,
                "the file holds " + std::to_string(content.size()) +
                    " bytes, too few for a glb header (12)");
  }
  const std::uint64_t declared = littleEndian32(content, 8);
  if (declared > content.size()) {
    throw Error(ErrorCode::Truncated, path,
                "the file holds " + std::to_string(content.size()) +
                    " bytes, but its glb header declares " + std::to_string(declared));
  }
  if (declared < 20) {
    throw Error(ErrorCode::Corrupt, path,
                "its glb header declares " + std::to_string(declared) +
                    " bytes, too few for a header and a chunk");
  }
  std::uint64_t at = 12;
  for (int chunk = 1; at + 8 <= declared; ++chunk) {
    const std::uint64_t length = littleEndian32(content, static_cast<std::size_t>(at));
    if (length > declared - at - 8) {
      throw Error(ErrorCode::Truncated, path,
                  "glb chunk " + std::to_string(chunk) + " at offset " + std::to_string(at) +
                      " declares " + std::to_string(length) + " bytes, but " +
                      std::to_string(declared - at - 8) + " follow it");
    }
    at += 8 + length;
  }
}

MeshFile importWithAssimp(const fs::path& path, Format format, std::uintmax_t fileSize,
                          const MeshReadOptions& options, meshio::Progress& progress) {
  const char* hint = format == Format::Obj    ? "obj"
                     : format == Format::Ply  ? "ply"
                     : format == Format::Stl  ? "stl"
                     : format == Format::Gltf ? "gltf"
                                              : "glb";
  meshio::ImportedScene scene =
      meshio::importInHelper(path, hint, formatLabel(format), fileSize, options, progress);
  if (scene.pieces.empty())
    throw Error(ErrorCode::Inconsistent, path, "the file holds no triangles");

  MeshFile file;
  file.format = formatName(format);
  MeshPart part;
  part.name = path.stem().string();
  TriangleMesh& mesh = part.mesh;
  const std::uint64_t dropped = scene.dropped;
  std::uint64_t vertexTotal = 0;
  for (const meshio::ImportedPiece& src : scene.pieces)
    vertexTotal += src.positions.size();
  if (vertexTotal > std::numeric_limits<std::uint32_t>::max()) {
    throw Error(ErrorCode::TooLarge, path,
                std::to_string(vertexTotal) + " vertices are more than 32-bit indices can address");
  }
  for (meshio::ImportedPiece& src : scene.pieces) {
    if (src.triangles.empty())
      continue;
    TriangleMesh piece;
    piece.positions = std::move(src.positions);
    piece.triangles = std::move(src.triangles);
    bool fileNormals = src.normals.size() == piece.positions.size();
    if (fileNormals) {
      piece.normals.reserve(src.normals.size());
      for (const glm::vec3& normal : src.normals) {
        // Zero (ASCII STL writers often leave "facet normal 0 0 0") or not a number: the
        // file's normals are not usable, and the mesh's own are computed instead.
        const float length = glm::length(normal);
        if (!std::isfinite(length) || length <= 0.0f) {
          fileNormals = false;
          break;
        }
        piece.normals.push_back(normal / length);
      }
    }
    if (!fileNormals) {
      piece.normals.clear();
      computeNormals(piece);
    }
    // Append, leaving out the vertices no triangle uses (those of points and lines).
    constexpr std::uint32_t kUnused = std::numeric_limits<std::uint32_t>::max();
    std::vector<std::uint32_t> local(piece.positions.size(), kUnused);
    for (const auto& t : piece.triangles) {
      for (std::uint32_t i : t) {
        if (i >= piece.positions.size()) {
          throw Error(ErrorCode::Corrupt, path,
                      "a face uses vertex " + std::to_string(i) + " of " +
                          std::to_string(piece.positions.size()));
        }
        local[i] = 0;  // used; numbered below
      }
    }
    for (std::size_t v = 0; v < piece.positions.size(); ++v) {
      if (local[v] == kUnused)
        continue;
      local[v] = static_cast<std::uint32_t>(mesh.positions.size());
      mesh.positions.push_back(piece.positions[v]);
      mesh.normals.push_back(piece.normals[v]);
    }
    for (const auto& t : piece.triangles)
      mesh.triangles.push_back({local[t[0]], local[t[1]], local[t[2]]});
  }
  if (dropped > 0) {
    file.notes.push_back(std::to_string(dropped) +
                         " points and lines of the file were left out (only triangles are shown)");
  }
  if (mesh.triangles.empty()) {
    throw Error(ErrorCode::Inconsistent, path,
                dropped > 0 ? "the file holds points or lines but no triangles"
                            : "the file holds no triangles");
  }
  file.parts.push_back(std::move(part));
  return file;
}

std::string readWholeFile(const fs::path& path, std::uintmax_t size) {
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw Error(ErrorCode::Unreadable, path, "cannot open the file for reading");
  std::string content(static_cast<std::size_t>(size), '\0');
  in.read(content.data(), static_cast<std::streamsize>(content.size()));
  if (static_cast<std::uintmax_t>(in.gcount()) != size)
    throw Error(ErrorCode::Unreadable, path, "could not read the whole file");
  return content;
}

}  // namespace

MeshFile readMeshFile(const fs::path& path, const MeshReadOptions& options) {
  meshio::Progress progress(path, options.progress);
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (ec || !fs::exists(status))
    throw Error(ErrorCode::NotFound, path, "no such file");
  if (fs::is_directory(status))
    throw Error(ErrorCode::UnknownFormat, path, "this is a folder, not a mesh file");
  const std::uintmax_t size = fs::file_size(path, ec);
  if (ec)
    throw Error(ErrorCode::Unreadable, path, "cannot get the file size: " + ec.message());
  if (size == 0)
    throw Error(ErrorCode::Truncated, path, "the file is empty");
  meshio::checkedMeshBytes(path, size, 1, "the " + std::to_string(size) + " bytes of the file",
                           options);
  const std::string content = readWholeFile(path, size);
  const std::string_view head = std::string_view(content).substr(0, kProbeBytes);
  const Format format = probeFormat(head, size, path);
  if (format == Format::Unknown)
    throw Error(ErrorCode::UnknownFormat, path, describeUnknown(head));
  progress.report(0.0);

  MeshFile file;
  switch (format) {
    case Format::Surf:
      file = meshio::readSurf(path, content, options, progress);
      break;
    case Format::Ply:
      checkPlyHeader(path, content, options);
      break;
    case Format::Stl:
      if (!isAsciiStl(head) || isBinaryStlSize(head, size))
        checkBinaryStl(path, content, options);
      else
        meshio::checkedMeshBytes(path, size, kTextBytesFactor, "reading the STL text", options);
      break;
    case Format::Glb:
      checkGlb(path, content);
      break;
    case Format::Obj:
    case Format::Gltf:
      meshio::checkedMeshBytes(path, size, kTextBytesFactor, "reading the mesh text", options);
      break;
    case Format::Unknown:
      break;
  }
  if (format != Format::Surf)
    file = importWithAssimp(path, format, size, options, progress);

  for (const MeshPart& part : file.parts) {
    try {
      checkMesh(part.mesh, path.string());
    } catch (const Error& e) {
      if (file.parts.size() == 1)
        throw;
      throw Error(e.code(), path, "material \"" + part.name + "\": " + e.reason());
    }
  }
  progress.report(1.0);
  return file;
}

bool looksLikeMesh(const fs::path& path) {
  try {
    std::error_code ec;
    if (!fs::is_regular_file(path, ec))
      return false;
    const std::uintmax_t size = fs::file_size(path, ec);
    if (ec || size == 0)
      return false;
    std::ifstream in(path, std::ios::binary);
    if (!in)
      return false;
    std::string head(kProbeBytes, '\0');
    in.read(head.data(), static_cast<std::streamsize>(head.size()));
    head.resize(static_cast<std::size_t>(in.gcount()));
    return probeFormat(head, size, path) != Format::Unknown;
  } catch (...) {
    return false;
  }
}

}  // namespace fluxel
