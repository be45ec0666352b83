#include "render/gl/GlRenderer.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <epoxy/gl.h>

#include "core/Error.h"
#include "render/MeshScene.h"
#include "render/PassPlan.h"
#include "render/RayGeometry.h"
#include "render/VolumeCache.h"
#include "render/gl/GlProgram.h"
#include "render/gl/VolumeBricks.h"

namespace fluxel {

namespace shaders {
extern const char* const raycast_comp;
extern const char* const blend_comp;
extern const char* const compose_comp;
extern const char* const mesh_vert;
extern const char* const mesh_frag;
}  // namespace shaders

namespace {

constexpr std::size_t kMaxChannels = kChannelsPerMarch;  // per texture and per march

// A float RGBA image of the frame's size with `layers` layers (one layer is
// still an array texture, so one image type serves every use).
struct ImageTexture {
  GLuint id = 0;
  std::size_t width = 0, height = 0, layers = 0;
  void ensure(std::size_t w, std::size_t h, std::size_t l = 1) {
    if (id && w == width && h == height && l <= layers)
      return;
    if (id)
      glDeleteTextures(1, &id);
    glCreateTextures(GL_TEXTURE_2D_ARRAY, 1, &id);
    glTextureStorage3D(id, 1, GL_RGBA32F, static_cast<GLsizei>(w), static_cast<GLsizei>(h),
                       static_cast<GLsizei>(l));
    width = w;
    height = h;
    layers = l;
  }
  ~ImageTexture() {
    if (id)
      glDeleteTextures(1, &id);
  }
};

// A texture of one format for render targets: 2D, or a 2D array.
struct TargetTexture {
  GLuint id = 0;
  GLenum format = GL_RGBA32F;
  std::size_t width = 0, height = 0, layers = 0;
  void ensure(GLenum f, std::size_t w, std::size_t h, std::size_t l) {
    if (id && f == format && w == width && h == height && l == layers)
      return;
    if (id)
      glDeleteTextures(1, &id);
    glCreateTextures(l ? GL_TEXTURE_2D_ARRAY : GL_TEXTURE_2D, 1, &id);
    if (l) {
      glTextureStorage3D(id, 1, f, static_cast<GLsizei>(w), static_cast<GLsizei>(h),
                         static_cast<GLsizei>(l));
    } else {
      glTextureStorage2D(id, 1, f, static_cast<GLsizei>(w), static_cast<GLsizei>(h));
    }
    glTextureParameteri(id, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTextureParameteri(id, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    format = f;
    width = w;
    height = h;
    layers = l;
  }
  ~TargetTexture() {
    if (id)
      glDeleteTextures(1, &id);
  }
};

// A mesh's vertices and triangles on the GPU, kept while it is drawn.
struct MeshBuffers {
  GLuint vao = 0, vertices = 0, indices = 0;
  GLsizei indexCount = 0;
  std::uint64_t lastFrame = 0;
  explicit MeshBuffers(const TriangleMesh& mesh) {
    std::vector<float> interleaved(mesh.positions.size() * 6);
    const bool hasNormals = mesh.normals.size() == mesh.positions.size();
    for (std::size_t i = 0; i < mesh.positions.size(); ++i) {
      const glm::vec3 n = hasNormals ? mesh.normals[i] : glm::vec3(0.0f);
      const float v[6] = {
          mesh.positions[i].x, mesh.positions[i].y, mesh.positions[i].z, n.x, n.y, n.z};
      std::copy(v, v + 6, interleaved.begin() + static_cast<std::ptrdiff_t>(i * 6));
    }
    glCreateBuffers(1, &vertices);
    glNamedBufferStorage(vertices, static_cast<GLsizeiptr>(interleaved.size() * sizeof(float)),
                         interleaved.data(), 0);
    glCreateBuffers(1, &indices);
    glNamedBufferStorage(indices,
                         static_cast<GLsizeiptr>(mesh.triangles.size() * 3 * sizeof(std::uint32_t)),
                         mesh.triangles.data(), 0);
    indexCount = static_cast<GLsizei>(mesh.triangles.size() * 3);
    glCreateVertexArrays(1, &vao);
    glVertexArrayVertexBuffer(vao, 0, vertices, 0, 6 * sizeof(float));
    glVertexArrayElementBuffer(vao, indices);
    for (GLuint a = 0; a < 2; ++a) {
      glEnableVertexArrayAttrib(vao, a);
      glVertexArrayAttribFormat(vao, a, 3, GL_FLOAT, GL_FALSE, a * 3 * sizeof(float));
      glVertexArrayAttribBinding(vao, a, 0);
    }
  }
  ~MeshBuffers() {
    glDeleteVertexArrays(1, &vao);
    glDeleteBuffers(1, &vertices);
    glDeleteBuffers(1, &indices);
  }
  MeshBuffers(const MeshBuffers&) = delete;
  MeshBuffers& operator=(const MeshBuffers&) = delete;
};

}  // namespace

struct GlRenderer::Impl {
  GlRendererOptions options;
  std::unique_ptr<GlProgram> blend;
  std::map<std::string, std::unique_ptr<GlProgram>> raycast;  // by defines

  // The ray caster compiled for what a march draws, on first use (see the
  // shader: masked SIMD execution makes unused code cost as if it ran).
  GlProgram& raycaster(const FrameRequest& request, const std::vector<March>& marches,
                       const std::vector<SlotBlend>& blends, const March& march, bool segmented) {
    unsigned shade = 0, boundary = 0, gamma = 0, mip = 0;
    std::string slotTable, compTable;
    for (std::size_t i = 0; i < march.channels.size(); ++i) {
      const std::size_t c = march.channels[i];
      const ChannelSettings& s = request.channels[c].settings;
      const shader::ChannelTf tf = channelTf(s);
      const bool isMip = march.slotOf[i] != march.mixedSlot && s.mip;
      mip |= (isMip ? 1u : 0u) << i;
      shade |= (tf.shading && !isMip ? 1u : 0u) << i;
      boundary |= (tf.boundary > 0.0f && !isMip ? 1u : 0u) << i;
      gamma |= (tf.gammaInv != 1.0f ? 1u : 0u) << i;
      // Appended piece by piece: `"," + std::to_string()` trips GCC 12's
      // -Wrestrict false positive at -O3.
      if (i) {
        slotTable += ',';
        compTable += ',';
      }
      slotTable += std::to_string(march.slotOf[i]);
      compTable += std::to_string(c % kMaxChannels);
    }
    const std::size_t index = static_cast<std::size_t>(&march - marches.data());
    const unsigned mipSlots = marchMipSlots(blends, index);
    const std::vector<unsigned> hiders = slotHiders(blends, index, march.slotCount);
    std::string hiderTable;
    for (std::size_t i = 0; i < hiders.size(); ++i) {
      if (i)
        hiderTable += "u,";
      hiderTable += std::to_string(hiders[i]);
    }
    const std::string n = std::to_string(march.channels.size());
    const std::string defines =
        "#define CHANNELS " + n + "\n#define SLOTS " + std::to_string(march.slotCount) +
        "\nconst int SLOT_TABLE[" + n + "] = int[](" + slotTable +
        ");\n#define SLOT_OF(c) SLOT_TABLE[c]\nconst int COMP_TABLE[" + n + "] = int[](" +
        compTable + ");\n#define COMP_OF(c) COMP_TABLE[c]\n#define MIXED_SLOT " +
        std::to_string(march.mixedSlot) + "\n#define MIP_SLOTS " + std::to_string(mipSlots) +
        "u\nconst uint HIDERS_TABLE[" + std::to_string(march.slotCount) + "] = uint[](" +
        hiderTable + "u);\n#define HIDERS_OF(s) HIDERS_TABLE[s]\n#define SHADE_MASK " +
        std::to_string(shade) + "u\n#define BOUNDARY_MASK " + std::to_string(boundary) +
        "u\n#define GAMMA_MASK " + std::to_string(gamma) + "u\n#define MIP_MASK " +
        std::to_string(mip) + "u\n#define DEPTH_CUE " +
        std::to_string(request.view.depthCue ? 1 : 0) + "\n#define SKIPPING " +
        std::to_string(options.emptySpaceSkipping ? 1 : 0) + "\n#define SEGMENTED " +
        std::to_string(segmented ? 1 : 0) + "\n";
    auto& program = raycast[defines];
    if (!program)
      program = std::make_unique<GlProgram>(shaders::raycast_comp, defines);
    return *program;
  }
  ImageTexture slotImage, accum, partImage;
  std::unique_ptr<GlProgram> compose, peel;
  TargetTexture surfaceColors, surfaceT, previousT, peelDepth;
  GLuint peelFramebuffer = 0;
  // By the mesh's id and its arrays' (a mesh is not changed once made).
  std::map<std::array<std::uintptr_t, 3>, std::unique_ptr<MeshBuffers>> meshBuffers;

  MeshBuffers& buffersFor(const TriangleMesh& mesh) {
    const std::array<std::uintptr_t, 3> key = {
        static_cast<std::uintptr_t>(mesh.id),
        reinterpret_cast<std::uintptr_t>(mesh.positions.data()),
        reinterpret_cast<std::uintptr_t>(mesh.triangles.data())};
    auto& entry = meshBuffers[key];
    if (!entry)
      entry = std::make_unique<MeshBuffers>(mesh);
    entry->lastFrame = frame;
    return *entry;
  }

  // The `layers` nearest surfaces of the meshes at each pixel of the
  // region, peeled one pass at a time into surfaceColors and surfaceT.
  void peelSurfaces(const FrameRequest& request, const RayGeometry& geo,
                    const std::vector<FrameMesh>& meshes, std::size_t layers,
                    const FrameRequest::Region& region) {
    const std::size_t W = region.width, H = region.height;
    if (!peel)
      peel = std::make_unique<GlProgram>(shaders::mesh_vert, shaders::mesh_frag, "");
    if (!peelFramebuffer)
      glCreateFramebuffers(1, &peelFramebuffer);
    surfaceColors.ensure(GL_RGBA32F, W, H, layers);
    surfaceT.ensure(GL_R32F, W, H, layers);
    previousT.ensure(GL_R32F, W, H, 0);
    peelDepth.ensure(GL_DEPTH_COMPONENT32F, W, H, 0);

    // The frame's clip space onto the region, rows from the top.
    const glm::vec2 F(static_cast<float>(request.width), static_cast<float>(request.height));
    const glm::vec2 R(static_cast<float>(W), static_cast<float>(H));
    const glm::vec2 off(static_cast<float>(region.x), static_cast<float>(region.y));
    glm::mat4 regionMap(1.0f);
    regionMap[0][0] = F.x / R.x;
    regionMap[3][0] = F.x / R.x - 2.0f * off.x / R.x - 1.0f;
    regionMap[1][1] = -F.y / R.y;
    regionMap[3][1] = F.y / R.y - 2.0f * off.y / R.y - 1.0f;

    GlProgram& pr = *peel;
    pr.set("viewProjection", geo.viewProjection);
    pr.set("inverseViewProjection", geo.inverseViewProjection);
    pr.set("viewDepthRow",
           glm::vec4(geo.view[0][2], geo.view[1][2], geo.view[2][2], geo.view[3][2]));
    pr.set("regionMap", regionMap);
    pr.set("pixelOffset", glm::ivec2(region.x, region.y));
    pr.set("frameSize", glm::ivec2(request.width, request.height));
    pr.set("previousT", 0);
    pr.set("peelEpsilon", 1e-5f * (geo.depthBack - geo.depthFront));
    pr.set("depthCueOn", request.view.depthCue ? 1 : 0);
    pr.set("depthFront", geo.depthFront);
    pr.set("depthBack", geo.depthBack);
    pr.set("depthCueScale", request.view.depthCueScale);
    pr.set("background", request.view.background);

    GLint previousFramebuffer = 0, viewport[4] = {};
    glGetIntegerv(GL_DRAW_FRAMEBUFFER_BINDING, &previousFramebuffer);
    glGetIntegerv(GL_VIEWPORT, viewport);
    const GLboolean depthWasOn = glIsEnabled(GL_DEPTH_TEST);
    const GLboolean blendWasOn = glIsEnabled(GL_BLEND);
    const GLboolean cullWasOn = glIsEnabled(GL_CULL_FACE);
    glBindFramebuffer(GL_FRAMEBUFFER, peelFramebuffer);
    glNamedFramebufferTexture(peelFramebuffer, GL_DEPTH_ATTACHMENT, peelDepth.id, 0);
    const GLenum targets[2] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1};
    glNamedFramebufferDrawBuffers(peelFramebuffer, 2, targets);
    glViewport(0, 0, static_cast<GLsizei>(W), static_cast<GLsizei>(H));
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glDepthMask(GL_TRUE);
    glDisable(GL_BLEND);
    glDisable(GL_CULL_FACE);
    pr.use();
    glBindTextureUnit(0, previousT.id);
    for (std::size_t layer = 0; layer < layers; ++layer) {
      glNamedFramebufferTextureLayer(peelFramebuffer, GL_COLOR_ATTACHMENT0, surfaceColors.id, 0,
                                     static_cast<GLint>(layer));
      glNamedFramebufferTextureLayer(peelFramebuffer, GL_COLOR_ATTACHMENT1, surfaceT.id, 0,
                                     static_cast<GLint>(layer));
      if (glCheckNamedFramebufferStatus(peelFramebuffer, GL_FRAMEBUFFER) !=
          GL_FRAMEBUFFER_COMPLETE) {
        throw Error(ErrorCode::Unsupported, "the mesh layers cannot be drawn on this GPU");
      }
      const float none[4] = {0.0f, 0.0f, 0.0f, 0.0f}, far[4] = {1e30f, 0.0f, 0.0f, 0.0f};
      const float one = 1.0f;
      glClearNamedFramebufferfv(peelFramebuffer, GL_COLOR, 0, none);
      glClearNamedFramebufferfv(peelFramebuffer, GL_COLOR, 1, far);
      glClearNamedFramebufferfv(peelFramebuffer, GL_DEPTH, 0, &one);
      pr.set("layer", static_cast<int>(layer));
      for (const FrameMesh& fm : meshes) {
        MeshBuffers& mb = buffersFor(*fm.mesh);
        pr.set("toRay", fm.toRay);
        pr.set("normalToRay", glm::mat4(fm.normalToRay));
        pr.set("color", fm.color);
        pr.set("opacity", fm.opacity);
        pr.set("lighting", fm.lighting);
        glBindVertexArray(mb.vao);
        glDrawElements(GL_TRIANGLES, mb.indexCount, GL_UNSIGNED_INT, nullptr);
      }
      glBindVertexArray(0);
      if (layer + 1 < layers) {
        glMemoryBarrier(GL_FRAMEBUFFER_BARRIER_BIT | GL_TEXTURE_FETCH_BARRIER_BIT);
        glCopyImageSubData(surfaceT.id, GL_TEXTURE_2D_ARRAY, 0, 0, 0, static_cast<GLint>(layer),
                           previousT.id, GL_TEXTURE_2D, 0, 0, 0, 0, static_cast<GLsizei>(W),
                           static_cast<GLsizei>(H), 1);
      }
    }
    glBindFramebuffer(GL_FRAMEBUFFER, static_cast<GLuint>(previousFramebuffer));
    glViewport(viewport[0], viewport[1], viewport[2], viewport[3]);
    if (!depthWasOn)
      glDisable(GL_DEPTH_TEST);
    if (blendWasOn)
      glEnable(GL_BLEND);
    if (cullWasOn)
      glEnable(GL_CULL_FACE);
    glMemoryBarrier(GL_SHADER_IMAGE_ACCESS_BARRIER_BIT | GL_TEXTURE_FETCH_BARRIER_BIT);
    // Buffers of meshes no longer drawn.
    for (auto it = meshBuffers.begin(); it != meshBuffers.end();)
      it = frame - it->second->lastFrame > 8 ? meshBuffers.erase(it) : std::next(it);
  }
  GLuint occupancy = 0;
  std::vector<double> occupancyKey;  // what `occupancy` was built for
  std::size_t maxEdge = 0;

  VolumeCache<VolumeBricks> cache;
  std::uint64_t frame = 0;

  // The textures of `volumes`, kept between frames when all of the
  // picture's (`totalBytes`) fit the budget; those of volumes drawn longest
  // ago go to make room.
  VolumeBricks& bricksFor(const std::vector<const Volume*>& volumes, std::size_t totalBytes) {
    const bool resident = totalBytes <= options.gpuBudgetBytes;
    cache.makeRoom(volumes, resident ? VolumeBricks::textureBytes(volumes) : 0,
                   options.gpuBudgetBytes, frame);
    return cache.get(
        volumes, frame, [&] { return std::make_unique<VolumeBricks>(volumes, maxEdge, resident); },
        [&](const VolumeBricks& kept) { return kept.resident() == resident; });
  }

  // Bit i of a block: march channel i has a voxel in [low, high] there.
  void uploadOccupancy(const VolumeBricks& vols, const FrameRequest& request, const March& march) {
    // Unchanged since the last march (a camera move): keep the texture.
    std::vector<double> key = {static_cast<double>(reinterpret_cast<std::uintptr_t>(&vols))};
    for (std::size_t i = 0; i < march.channels.size(); ++i) {
      const RenderChannel& rc = request.channels[march.channels[i]];
      const ValueMap map = valueMap(*rc.volume, rc.settings);
      key.insert(key.end(),
                 {static_cast<double>(march.channels[i]), map.scale, map.bias, rc.settings.low,
                  rc.settings.high, static_cast<double>(rc.volume->id()),
                  static_cast<double>(rc.volume->version())});
    }
    if (occupancy && key == occupancyKey)
      return;
    occupancyKey = key;
    std::vector<const BlockRanges*> ranges;
    for (std::size_t c : march.channels)
      ranges.push_back(&vols.blockRanges(c % kMaxChannels));
    const auto grid = ranges[0]->grid;
    const std::vector<std::uint8_t> occupied = marchOccupancy(request, march, ranges);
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

namespace {
std::atomic<std::size_t> gpuBudget{0};
}  // namespace

std::size_t defaultGpuBudget() {
  const std::size_t set = gpuBudget.load();
  return set ? set : std::size_t{3} << 30;
}

void setDefaultGpuBudget(std::size_t bytes) {
  gpuBudget.store(bytes);
}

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
  if (impl_->peelFramebuffer)
    glDeleteFramebuffers(1, &impl_->peelFramebuffer);
}

void GlRenderer::setGpuBudget(std::size_t bytes) {
  impl_->options.gpuBudgetBytes = bytes;
}

std::size_t GlRenderer::residentBytes() const {
  return impl_->cache.bytes();
}

void GlRenderer::clearCache() {
  impl_->occupancyKey.clear();
  impl_->cache.clear();
  impl_->meshBuffers.clear();
}

Image GlRenderer::draw(const FrameRequest& request) {
  checkRequest(request);
  const RayGeometry geo = makeRayGeometry(request);
  const std::vector<RenderPass> passes = planPasses(request);
  Impl& m = *impl_;
  ++m.frame;
  m.cache.evict(m.frame);
  // The slots and the frame cover only the region drawn; rays are those of
  // the whole frame's pixels there.
  const FrameRequest::Region region = drawnRegion(request);
  const std::size_t W = region.width, H = region.height;
  const std::vector<FrameMesh> meshes = frameMeshes(request);
  const std::size_t layers = peelLayerCount(request, meshes);
  if (passes.empty() && layers == 0)
    return finishFrame(std::vector<glm::vec4>(W * H, glm::vec4(0.0f)), W, H,
                       request.view.background);
  std::vector<March> marches;
  std::vector<SlotBlend> blends;
  planMarches(request, passes, marches, blends);
  if (!marches.empty()) {
    m.slotImage.ensure(
        W, H, marches.back().slotBase + static_cast<std::size_t>(marches.back().slotCount));
  }
  m.accum.ensure(W, H);
  // With meshes: their nearest surfaces first; the volume is then marched
  // part by part between them, each part composited under the frame.
  if (layers > 0) {
    m.peelSurfaces(request, geo, meshes, layers, region);
    m.partImage.ensure(W, H);
  }
  const bool segmented = layers > 0;
  const std::size_t parts = layers + 1;

  // The request's channels, four to a texture, visible or not (so hiding a
  // channel does not rebuild textures).
  std::vector<std::vector<const Volume*>> textures((request.channels.size() + kMaxChannels - 1) /
                                                   kMaxChannels);
  for (std::size_t c = 0; c < request.channels.size(); ++c)
    textures[c / kMaxChannels].push_back(request.channels[c].volume);
  std::size_t totalBytes = 0;
  for (const auto& t : textures)
    totalBytes += VolumeBricks::textureBytes(t);

  const GLuint groupsX = static_cast<GLuint>((W + 7) / 8),
               groupsY = static_cast<GLuint>((H + 7) / 8);
  const glm::mat4 inverseView = glm::inverse(geo.view);
  const glm::vec3 eye = glm::vec3(inverseView[3]);

  for (std::size_t part = 0; part < parts; ++part) {
    for (const March& march : marches) {
      GlProgram& rc = m.raycaster(request, marches, blends, march, segmented);
      rc.set("inverseViewProjection", geo.inverseViewProjection);
      rc.set("viewDepthRow",
             glm::vec4(geo.view[0][2], geo.view[1][2], geo.view[2][2], geo.view[3][2]));
      rc.set("halfSize", geo.halfSize);
      rc.set("extent", geo.extent);
      rc.set("spacing", geo.spacing);
      rc.set("minSpacing", geo.minSpacing);
      rc.set("opacitySpacing", geo.opacitySpacing);
      rc.set("depthFront", geo.depthFront);
      rc.set("depthBack", geo.depthBack);
      rc.set("depthCueScale", request.view.depthCueScale);
      rc.set("background", request.view.background);
      rc.set("jitterOn", request.jitter ? 1 : 0);
      rc.set("frameIndex", static_cast<unsigned>(request.frameIndex));
      rc.set("imageSize", glm::ivec2(W, H));
      rc.set("pixelOffset", glm::ivec2(region.x, region.y));
      rc.set("frameSize", glm::ivec2(request.width, request.height));
      rc.set("volume", 0);
      rc.set("occupancy", 1);
      rc.set("slotBase", static_cast<int>(march.slotBase));
      rc.set("sampleRate", march.sampleRate);
      if (segmented) {
        rc.set("part", static_cast<int>(part));
        rc.set("surfaceCount", static_cast<int>(layers));
      }
      for (std::size_t i = 0; i < march.channels.size(); ++i) {
        const RenderChannel& ch = request.channels[march.channels[i]];
        const ValueMap map = valueMap(*ch.volume, ch.settings);
        rc.set("tfs[" + std::to_string(i) + "]", channelTf(ch.settings));
        rc.set("valueMaps[" + std::to_string(i) + "]", glm::vec2(map.scale, map.bias));
      }
      VolumeBricks& vols = m.bricksFor(textures[march.texture], totalBytes);
      m.uploadOccupancy(vols, request, march);
      glBindTextureUnit(1, m.occupancy);
      rc.set("blockSize", glm::vec3(BlockRanges::kBlock) / geo.extent);
      rc.set("blockOrigin", glm::vec3(0.0f));

      // Bricks front to back: nearest centre first.
      const auto& bricks = vols.bricks();
      std::vector<std::size_t> order(bricks.size());
      std::vector<float> distance(bricks.size());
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
      glBindImageTexture(0, m.slotImage.id, 0, GL_TRUE, 0, GL_READ_WRITE, GL_RGBA32F);
      if (segmented) {
        glBindImageTexture(2, m.surfaceT.id, 0, GL_TRUE, 0, GL_READ_ONLY, GL_R32F);
        glBindImageTexture(3, m.accum.id, 0, GL_FALSE, 0, GL_READ_ONLY, GL_RGBA32F);
      }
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
        glBindTextureUnit(0, vols.bind(b));
        glDispatchCompute(groupsX, groupsY, 1);
        glMemoryBarrier(GL_SHADER_IMAGE_ACCESS_BARRIER_BIT);
        vols.unbind(b);
      }
    }

    GlProgram& bl = *m.blend;
    bl.set("imageSize", glm::ivec2(W, H));
    bool firstPass = true;
    for (const SlotBlend& sb : blends) {
      bl.set("layer", static_cast<int>(marches[sb.march].slotBase) + sb.slot);
      bl.set("mip", sb.mip ? 1 : 0);
      bl.set("blendAdd", sb.add ? 1 : 0);
      bl.set("tf", channelTf(request.channels[sb.channel].settings));
      bl.set("firstPass", firstPass ? 1 : 0);
      firstPass = false;
      bl.use();
      glBindImageTexture(0, m.slotImage.id, 0, GL_TRUE, 0, GL_READ_ONLY, GL_RGBA32F);
      glBindImageTexture(1, segmented ? m.partImage.id : m.accum.id, 0, GL_FALSE, 0, GL_READ_WRITE,
                         GL_RGBA32F);
      glDispatchCompute(groupsX, groupsY, 1);
      glMemoryBarrier(GL_SHADER_IMAGE_ACCESS_BARRIER_BIT | GL_TEXTURE_UPDATE_BARRIER_BIT);
    }
    if (segmented) {
      if (!m.compose)
        m.compose = std::make_unique<GlProgram>(shaders::compose_comp);
      GlProgram& co = *m.compose;
      co.set("imageSize", glm::ivec2(W, H));
      co.set("part", static_cast<int>(part));
      co.set("surfaceCount", static_cast<int>(layers));
      co.set("hasVolume", blends.empty() ? 0 : 1);
      co.use();
      glBindImageTexture(0, m.partImage.id, 0, GL_TRUE, 0, GL_READ_ONLY, GL_RGBA32F);
      glBindImageTexture(1, m.accum.id, 0, GL_FALSE, 0, GL_READ_WRITE, GL_RGBA32F);
      glBindImageTexture(2, m.surfaceColors.id, 0, GL_TRUE, 0, GL_READ_ONLY, GL_RGBA32F);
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
