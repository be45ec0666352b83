#include "render/gl/VolumeBricks.h"

#include <algorithm>
#include <limits>

#include "core/Error.h"
#include "core/Parallel.h"

namespace fluxel {

namespace {

// Texture components for `n` channels: three are stored as four, since
// drivers pad RGB texels anyway and RGBA is their fast path.
std::size_t texelComponents(std::size_t n) {
  return n == 3 ? 4 : n;
}

}  // namespace

std::size_t VolumeBricks::textureBytes(const std::vector<const Volume*>& volumes) {
  if (volumes.empty())
    return 0;
  const Extent e = volumes[0]->extent();
  return e.x * e.y * e.z * texelComponents(volumes.size()) *
         bytesPerVoxel(storedVoxelType(volumes));
}

VolumeBricks::VolumeBricks(std::vector<const Volume*> volumes, std::size_t maxEdge, bool resident)
    : volumes_(std::move(volumes)), resident_(resident) {
  if (volumes_.empty() || volumes_.size() > 4)
    throw Error(ErrorCode::InvalidArgument, "a texture holds one to four channels");
  type_ = storedVoxelType(volumes_);
  const Extent e = volumes_[0]->extent();
  const std::size_t n[3] = {e.x, e.y, e.z};
  // Owned size per brick: a multiple of the block size that leaves room for
  // the apron inside the largest texture.
  std::array<std::size_t, 3> owned{};
  for (int a = 0; a < 3; ++a) {
    if (n[a] <= maxEdge) {
      owned[a] = n[a];
    } else {
      if (maxEdge < BlockRanges::kBlock + 2 * kApron) {
        throw Error(ErrorCode::InvalidArgument, "brick size too small");
      }
      owned[a] = (maxEdge - 2 * kApron) / BlockRanges::kBlock * BlockRanges::kBlock;
    }
  }
  for (std::size_t z = 0; z < n[2]; z += owned[2]) {
    for (std::size_t y = 0; y < n[1]; y += owned[1]) {
      for (std::size_t x = 0; x < n[0]; x += owned[0]) {
        Brick b;
        const std::size_t start[3] = {x, y, z};
        for (int a = 0; a < 3; ++a) {
          b.begin[a] = start[a];
          b.end[a] = std::min(start[a] + owned[a], n[a]);
          b.regionBegin[a] = b.begin[a] >= kApron ? b.begin[a] - kApron : 0;
          b.regionEnd[a] = std::min(b.end[a] + kApron, n[a]);
        }
        bricks_.push_back(b);
      }
    }
  }
  for (const Volume* v : volumes_)
    ranges_.push_back(fluxel::blockRanges(*v));
}

VolumeBricks::~VolumeBricks() {
  for (Brick& b : bricks_) {
    if (b.texture)
      glDeleteTextures(1, &b.texture);
  }
}

GLuint VolumeBricks::bind(std::size_t index) {
  Brick& b = bricks_.at(index);
  if (!b.texture)
    upload(b);
  return b.texture;
}

void VolumeBricks::unbind(std::size_t index) {
  Brick& b = bricks_.at(index);
  if (!resident_ && b.texture) {
    glDeleteTextures(1, &b.texture);
    b.texture = 0;
  }
}

void VolumeBricks::upload(Brick& b) {
  const Extent e = volumes_[0]->extent();
  const std::size_t n = volumes_.size(), texel = texelComponents(n);
  static const GLenum formats[] = {GL_RED, GL_RG, GL_RGBA, GL_RGBA};
  static const GLenum internal8[] = {GL_R8, GL_RG8, GL_RGBA8, GL_RGBA8};
  static const GLenum internal16[] = {GL_R16, GL_RG16, GL_RGBA16, GL_RGBA16};
  static const GLenum internal32[] = {GL_R32F, GL_RG32F, GL_RGBA32F, GL_RGBA32F};
  GLenum internal = internal8[n - 1], type = GL_UNSIGNED_BYTE;
  if (type_ == VoxelType::UInt16) {
    internal = internal16[n - 1];
    type = GL_UNSIGNED_SHORT;
  } else if (type_ == VoxelType::Float32) {
    internal = internal32[n - 1];
    type = GL_FLOAT;
  }
  glCreateTextures(GL_TEXTURE_3D, 1, &b.texture);
  const auto w = static_cast<GLsizei>(b.regionEnd[0] - b.regionBegin[0]);
  const auto h = static_cast<GLsizei>(b.regionEnd[1] - b.regionBegin[1]);
  const auto d = static_cast<GLsizei>(b.regionEnd[2] - b.regionBegin[2]);
  glTextureStorage3D(b.texture, 1, internal, w, h, d);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  if (n == 1 && volumes_[0]->type() == type_) {
    // One channel: the sub-box is read straight out of the volume.
    glPixelStorei(GL_UNPACK_ROW_LENGTH, static_cast<GLint>(e.x));
    glPixelStorei(GL_UNPACK_IMAGE_HEIGHT, static_cast<GLint>(e.y));
    glPixelStorei(GL_UNPACK_SKIP_PIXELS, static_cast<GLint>(b.regionBegin[0]));
    glPixelStorei(GL_UNPACK_SKIP_ROWS, static_cast<GLint>(b.regionBegin[1]));
    glPixelStorei(GL_UNPACK_SKIP_IMAGES, static_cast<GLint>(b.regionBegin[2]));
    glTextureSubImage3D(b.texture, 0, 0, 0, 0, w, h, d, GL_RED, type, volumes_[0]->bytes().data());
    glPixelStorei(GL_UNPACK_ROW_LENGTH, 0);
    glPixelStorei(GL_UNPACK_IMAGE_HEIGHT, 0);
    glPixelStorei(GL_UNPACK_SKIP_PIXELS, 0);
    glPixelStorei(GL_UNPACK_SKIP_ROWS, 0);
    glPixelStorei(GL_UNPACK_SKIP_IMAGES, 0);
  } else {
    // Channels interleaved one slice at a time, so staging stays small.
    visitVoxelType(type_, [&](auto tag) {
      using T = decltype(tag);
      const std::size_t sw = static_cast<std::size_t>(w), sh = static_cast<std::size_t>(h);
      std::vector<T> slice(sw * sh * texel, T{});
      for (std::size_t z = b.regionBegin[2]; z < b.regionEnd[2]; ++z) {
        for (std::size_t c = 0; c < n; ++c) {
          const Volume& v = *volumes_[c];
          const bool promote = v.type() != type_;  // to normalized floats
          const float norm = textureNormalization(v.type());
          for (std::size_t y = 0; y < sh; ++y) {
            const std::size_t gy = b.regionBegin[1] + y;
            T* out = slice.data() + y * sw * texel + c;
            if (!promote) {
              const T* line = v.voxels<T>().data() + (z * e.y + gy) * e.x + b.regionBegin[0];
              for (std::size_t x = 0; x < sw; ++x)
                out[x * texel] = line[x];
            } else {
              for (std::size_t x = 0; x < sw; ++x) {
                out[x * texel] = static_cast<T>(
                    static_cast<float>(v.valueAt(b.regionBegin[0] + x, gy, z)) * norm);
              }
            }
          }
        }
        glTextureSubImage3D(b.texture, 0, 0, 0, static_cast<GLint>(z - b.regionBegin[2]), w, h, 1,
                            formats[texel - 1], type, slice.data());
      }
    });
  }
  glTextureParameteri(b.texture, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
  glTextureParameteri(b.texture, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  for (GLenum wrap : {GL_TEXTURE_WRAP_S, GL_TEXTURE_WRAP_T, GL_TEXTURE_WRAP_R}) {
    glTextureParameteri(b.texture, wrap, GL_CLAMP_TO_EDGE);
  }
  if (glGetError() != GL_NO_ERROR) {
    glDeleteTextures(1, &b.texture);
    b.texture = 0;
    throw Error(ErrorCode::TooLarge, "the GPU cannot hold a volume brick of " + std::to_string(w) +
                                         "×" + std::to_string(h) + "×" + std::to_string(d));
  }
}

}  // namespace fluxel
