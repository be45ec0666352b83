#include "render/gl/GlRenderer.h"

#include <algorithm>
#include <map>
#include <string>
#include <vector>

#include <epoxy/gl.h>

#include "core/Error.h"
#include "render/PassPlan.h"
#include "render/RayGeometry.h"
#include "render/gl/GlProgram.h"
#include "render/gl/VolumeBricks.h"

namespace fluxel {

namespace shaders {
extern const char* const raycast_comp;
extern const char* const blend_comp;
}  // namespace shaders

namespace {

constexpr int kMaxChannels = 4;

// A float RGBA image texture of the frame's size.
struct ImageTexture {
  GLuint id = 0;
  std::size_t width = 0, height = 0;
  void ensure(std::size_t w, std::size_t h) {
    if (id && w == width && h == height)
      return;
    if (id)
      glDeleteTextures(1, &id);
    glCreateTextures(GL_TEXTURE_2D, 1, &id);
    glTextureStorage2D(id, 1, GL_RGBA32F, static_cast<GLsizei>(w), static_cast<GLsizei>(h));
    width = w;
    height = h;
  }
  ~ImageTexture() {
    if (id)
      glDeleteTextures(1, &id);
  }
};

}  // namespace

struct GlRenderer::Impl {
  GlRendererOptions options;
  std::unique_ptr<GlProgram> raycast[kMaxChannels], blend;

  // The ray caster compiled for `count` channels, on first use.
  GlProgram& raycaster(std::size_t count) {
    auto& program = raycast[count - 1];
    if (!program) {
      program = std::make_unique<GlProgram>(shaders::raycast_comp,
                                            "#define CHANNELS " + std::to_string(count) + "\n");
    }
    return *program;
  }
  ImageTexture passImage, accum;
  GLuint occupancy = 0;
  std::size_t maxEdge = 0;

  struct CacheEntry {
    std::unique_ptr<VolumeBricks> bricks;
    std::uint64_t version = 0;
    std::uint64_t lastFrame = 0;
  };
  std::map<std::uint64_t, CacheEntry> cache;  // by Volume::id()
  std::uint64_t frame = 0;

  VolumeBricks& bricksFor(const Volume& v, std::size_t totalBytes) {
    CacheEntry& entry = cache[v.id()];
    if (!entry.bricks || entry.version != v.version() || &entry.bricks->volume() != &v) {
      entry.bricks =
          std::make_unique<VolumeBricks>(v, maxEdge, totalBytes <= options.gpuBudgetBytes);
      entry.version = v.version();
    }
    entry.lastFrame = frame;
    return *entry.bricks;
  }

  // Volumes not drawn for a while (closed datasets, discarded filter
  // results) give their textures back.
  void evictUnused() {
    for (auto it = cache.begin(); it != cache.end();) {
      it = frame - it->second.lastFrame > 16 ? cache.erase(it) : std::next(it);
    }
  }

  void uploadOccupancy(const std::vector<VolumeBricks*>& vols, const FrameRequest& request,
                       const RenderPass& pass) {
    const auto grid = vols[0]->blockGrid();
    const std::size_t blocks = grid[0] * grid[1] * grid[2];
    std::vector<std::uint8_t> occupied(blocks, 0);
    for (std::size_t i = 0; i < pass.channels.size(); ++i) {
      const RenderChannel& rc = request.channels[pass.channels[i]];
      const ValueMap map = valueMap(*rc.volume, rc.settings);
      const float margin = 1e-4f;
      const auto& lo = vols[i]->blockMin();
      const auto& hi = vols[i]->blockMax();
      for (std::size_t b = 0; b < blocks; ++b) {
        const float vmin = lo[b] * map.scale + map.bias, vmax = hi[b] * map.scale + map.bias;
        if (vmax >= rc.settings.low - margin && vmin <= rc.settings.high + margin) {
          occupied[b] = static_cast<std::uint8_t>(occupied[b] | (1u << i));
        }
      }
    }
    if (occupancy)
      glDeleteTextures(1, &occupancy);
    glCreateTextures(GL_TEXTURE_3D, 1, &occupancy);
    glTextureStorage3D(occupancy, 1, GL_R8UI, static_cast<GLsizei>(grid[0]),
                       static_cast<GLsizei>(grid[1]), static_cast<GLsizei>(grid[2]));
    // Integer textures are incomplete (and read as 0) with linear filtering.
    glTextureParameteri(occupancy, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTextureParameteri(occupancy, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glTextureSubImage3D(occupancy, 0, 0, 0, 0, static_cast<GLsizei>(grid[0]),
                        static_cast<GLsizei>(grid[1]), static_cast<GLsizei>(grid[2]),
                        GL_RED_INTEGER, GL_UNSIGNED_BYTE, occupied.data());
  }
};

GlRenderer::GlRenderer(GlRendererOptions options) : impl_(std::make_unique<Impl>()) {
  impl_->options = options;
  impl_->blend = std::make_unique<GlProgram>(shaders::blend_comp);
  GLint max3d = 0;
  glGetIntegerv(GL_MAX_3D_TEXTURE_SIZE, &max3d);
  impl_->maxEdge = static_cast<std::size_t>(max3d);
  if (options.maxBrickEdge)
    impl_->maxEdge = std::min(impl_->maxEdge, options.maxBrickEdge);
}

GlRenderer::~GlRenderer() {
  if (impl_->occupancy)
    glDeleteTextures(1, &impl_->occupancy);
}

void GlRenderer::clearCache() {
  impl_->cache.clear();
}

Image GlRenderer::render(const FrameRequest& request) {
  checkRequest(request);
  const RayGeometry geo = makeRayGeometry(request);
  const std::vector<RenderPass> passes = planPasses(request);
  Impl& m = *impl_;
  ++m.frame;
  m.evictUnused();
  const std::size_t W = request.width, H = request.height;
  if (passes.empty())
    return finishFrame(std::vector<glm::vec4>(W * H, glm::vec4(0.0f)), W, H,
                       request.view.background);
  m.passImage.ensure(W, H);
  m.accum.ensure(W, H);

  std::size_t totalBytes = 0;
  for (const RenderChannel& c : request.channels)
    totalBytes += c.volume->byteSize();

  auto setFrameUniforms = [&](GlProgram& rc, std::size_t count) {
    rc.set("inverseViewProjection", geo.inverseViewProjection);
    rc.set("viewDepthRow",
           glm::vec4(geo.view[0][2], geo.view[1][2], geo.view[2][2], geo.view[3][2]));
    rc.set("halfSize", geo.halfSize);
    rc.set("extent", geo.extent);
    rc.set("spacing", geo.spacing);
    rc.set("minSpacing", geo.minSpacing);
    rc.set("depthFront", geo.depthFront);
    rc.set("depthBack", geo.depthBack);
    rc.set("depthCueOn", request.view.depthCue ? 1 : 0);
    rc.set("depthCueScale", request.view.depthCueScale);
    rc.set("background", request.view.background);
    rc.set("jitterOn", request.jitter ? 1 : 0);
    rc.set("frameIndex", static_cast<unsigned>(request.frameIndex));
    rc.set("imageSize", glm::ivec2(W, H));
    rc.set("occupancy", kMaxChannels);
    rc.set("skipping", m.options.emptySpaceSkipping ? 1 : 0);
    for (std::size_t i = 0; i < count; ++i) {
      rc.set("volumes[" + std::to_string(i) + "]", static_cast<int>(i));
    }
  };
  const GLuint groupsX = static_cast<GLuint>((W + 7) / 8),
               groupsY = static_cast<GLuint>((H + 7) / 8);

  bool firstPass = true;
  for (const RenderPass& pass : passes) {
    for (std::size_t first = 0; first < pass.channels.size(); first += kMaxChannels) {
      // More channels than texture slots mix in groups; rare (depth mode, >4).
      const std::size_t count = std::min<std::size_t>(kMaxChannels, pass.channels.size() - first);
      std::vector<VolumeBricks*> vols;
      GlProgram& rc = m.raycaster(count);
      setFrameUniforms(rc, count);
      rc.set("mip", pass.mip ? 1 : 0);
      rc.set("sampleRate", pass.sampleRate);
      for (std::size_t i = 0; i < count; ++i) {
        const RenderChannel& ch = request.channels[pass.channels[first + i]];
        vols.push_back(&m.bricksFor(*ch.volume, totalBytes));
        const ValueMap map = valueMap(*ch.volume, ch.settings);
        rc.set("tfs[" + std::to_string(i) + "]", channelTf(ch.settings));
        rc.set("valueMaps[" + std::to_string(i) + "]", glm::vec2(map.scale, map.bias));
      }
      m.uploadOccupancy(vols, request,
                        RenderPass{std::vector<std::size_t>(
                                       pass.channels.begin() + static_cast<long>(first),
                                       pass.channels.begin() + static_cast<long>(first + count)),
                                   pass.mip, pass.sampleRate, pass.blend});
      glBindTextureUnit(kMaxChannels, m.occupancy);
      const auto grid = vols[0]->blockGrid();
      rc.set("blockSize", glm::vec3(VolumeBricks::kBlock) / geo.extent);
      rc.set("blockOrigin", glm::vec3(0.0f));
      (void)grid;

      // Bricks front to back: nearest centre first.
      const auto& bricks = vols[0]->bricks();
      std::vector<std::size_t> order(bricks.size());
      std::vector<float> distance(bricks.size());
      const glm::mat4 inverseView = glm::inverse(geo.view);
      const glm::vec3 eye = glm::vec3(inverseView[3]);
      for (std::size_t b = 0; b < bricks.size(); ++b) {
        order[b] = b;
        glm::vec3 centre;
        for (int a = 0; a < 3; ++a) {
          centre[a] =
              0.5f * static_cast<float>(bricks[b].begin[a] + bricks[b].end[a]) / geo.extent[a];
        }
        const glm::vec3 world(centre.x * 2.0f * geo.halfSize.x - geo.halfSize.x,
                              geo.halfSize.y - centre.y * 2.0f * geo.halfSize.y,
                              geo.halfSize.z - centre.z * 2.0f * geo.halfSize.z);
        distance[b] = request.view.camera.projection == Projection::Orthographic
                          ? -(geo.view * glm::vec4(world, 1.0f)).z
                          : glm::length(world - eye);
      }
      std::sort(order.begin(), order.end(),
                [&](std::size_t a, std::size_t b) { return distance[a] < distance[b]; });

      rc.use();
      glBindImageTexture(0, m.passImage.id, 0, GL_FALSE, 0, GL_READ_WRITE, GL_RGBA32F);
      bool firstBrick = true;
      for (std::size_t b : order) {
        const VolumeBricks::Brick& brick = bricks[b];
        rc.set("firstBrick", firstBrick ? 1 : 0);
        firstBrick = false;
        glm::vec3 lo, hi, scale, offset;
        for (int a = 0; a < 3; ++a) {
          const float n = geo.extent[a];
          lo[a] = static_cast<float>(brick.begin[a]) / n;
          // The far face of the volume belongs to the last brick.
          hi[a] = brick.end[a] == static_cast<std::size_t>(n)
                      ? 1.0f + 1e-4f
                      : static_cast<float>(brick.end[a]) / n;
          const float r0 = static_cast<float>(brick.regionBegin[a]);
          const float r1 = static_cast<float>(brick.regionEnd[a]);
          scale[a] = n / (r1 - r0);
          offset[a] = -r0 / (r1 - r0);
        }
        rc.set("brickMin", lo);
        rc.set("brickMax", hi);
        rc.set("brickScale", scale);
        rc.set("brickOffset", offset);
        for (std::size_t i = 0; i < count; ++i)
          glBindTextureUnit(static_cast<GLuint>(i), vols[i]->bind(b));
        glDispatchCompute(groupsX, groupsY, 1);
        glMemoryBarrier(GL_SHADER_IMAGE_ACCESS_BARRIER_BIT);
        for (std::size_t i = 0; i < count; ++i)
          vols[i]->unbind(b);
      }

      GlProgram& bl = *m.blend;
      bl.set("mip", pass.mip ? 1 : 0);
      bl.set("blendAdd", (pass.blend == PassBlend::Add || first > 0) ? 1 : 0);
      bl.set("tf", channelTf(request.channels[pass.channels[first]].settings));
      bl.set("imageSize", glm::ivec2(W, H));
      bl.set("firstPass", firstPass ? 1 : 0);
      firstPass = false;
      bl.use();
      glBindImageTexture(0, m.passImage.id, 0, GL_FALSE, 0, GL_READ_ONLY, GL_RGBA32F);
      glBindImageTexture(1, m.accum.id, 0, GL_FALSE, 0, GL_READ_WRITE, GL_RGBA32F);
      glDispatchCompute(groupsX, groupsY, 1);
      glMemoryBarrier(GL_SHADER_IMAGE_ACCESS_BARRIER_BIT | GL_TEXTURE_UPDATE_BARRIER_BIT);
    }
  }

  std::vector<glm::vec4> pixels(W * H);
  glGetTextureImage(m.accum.id, 0, GL_RGBA, GL_FLOAT,
                    static_cast<GLsizei>(pixels.size() * sizeof(glm::vec4)), pixels.data());
  if (const GLenum error = glGetError(); error != GL_NO_ERROR) {
    throw Error(ErrorCode::Unsupported,
                "OpenGL error " + std::to_string(error) + " while rendering");
  }
  return finishFrame(pixels, W, H, request.view.background);
}

}  // namespace fluxel
