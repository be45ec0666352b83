// Ray casting of up to four channels in one march: a compute shader
// invocation per pixel steps front to back through the volume, or one brick
// of it, reading every channel with one fetch of a multi-component texture.
// Each channel goes to an output slot (a layer of the slot image): channels
// sharing a slot mix per sample (depth mode); a channel alone in its slot is
// an independent render (layered, composite); a MIP channel keeps its
// maximum in .r. Bricks are drawn front to back, each added under what the
// nearer bricks left in the slots. Included after RayMath.glsl.
//
// Each program variant is compiled for what it draws, because SIMD software
// rasterizers (llvmpipe) execute both sides of every branch under a lane
// mask: code left in "just in case" costs as much as code that runs.
//   CHANNELS   1 to 4; loops over channels unroll, so indexes are constants
//   SLOTS      output slots, 1 to CHANNELS
//   SLOT_OF(c) the slot of channel c
//   COMP_OF(c) the texture component holding channel c
//   MIXED_SLOT the slot whose channels mix, or -1
//   MIP_SLOTS  bit s: slot s holds a MIP
//   HIDERS_OF(s) bit u: slot u is laid over slot s, hiding it when opaque
//   SHADE_MASK, BOUNDARY_MASK, GAMMA_MASK, MIP_MASK  bit c: channel c shades,
//              extracts boundaries, has a gamma other than 1, is a MIP
//   DEPTH_CUE, SKIPPING  0 or 1
//   SEGMENTED  1: meshes split the ray; this dispatch marches the part
//              between surfaces part - 1 and part (compose.comp)
layout(local_size_x = 8, local_size_y = 8) in;

layout(rgba32f, binding = 0) uniform image2DArray slotImage;
uniform int slotBase;  // layer of slot 0

uniform sampler3D volume;
uniform ChannelTf tfs[CHANNELS];
uniform vec2 valueMaps[CHANNELS];  // normalized = stored × x + y
uniform int firstBrick;            // 1: the slots hold nothing yet

uniform mat4 inverseViewProjection;
uniform vec4 viewDepthRow;  // third row of the view matrix
uniform vec3 halfSize;
uniform vec3 extent;        // voxels of the whole volume
uniform vec3 spacing;
uniform float minSpacing;
uniform float opacitySpacing;  // alpha is per step of this length
uniform float sampleRate;  // samples per voxel along the ray
uniform float depthFront;
uniform float depthBack;
uniform float depthCueScale;
uniform vec3 background;
uniform int jitterOn;
uniform uint frameIndex;
uniform ivec2 imageSize;    // the slots: the region of the frame drawn
uniform ivec2 pixelOffset;  // where that region starts in the frame
uniform ivec2 frameSize;    // the whole frame, which the rays are of

// Mesh surfaces peeled for this frame: their distances along each ray
// (1e30 where a layer has none), and what the frame holds in front.
#if SEGMENTED
layout(r32f, binding = 2) readonly uniform image2DArray surfaceT;
layout(rgba32f, binding = 3) readonly uniform image2D frameSoFar;
uniform int part;
uniform int surfaceCount;
#endif

// The brick being drawn: its region in whole-volume texture coordinates,
// and the affine map from those coordinates to the brick texture's.
uniform vec3 brickMin;
uniform vec3 brickMax;
uniform vec3 brickScale;
uniform vec3 brickOffset;

// Empty-space skipping: one texel per block, bit c set when a voxel that the
// block's samples can touch is inside channel c's [low, high].
uniform usampler3D occupancy;
uniform vec3 blockSize;     // in whole-volume texture coordinates
uniform vec3 blockOrigin;   // texture coordinate where block (0,0,0) starts

bool channelHas(uint mask, int c) { return (mask & (1u << uint(c))) != 0u; }

const uint GRADIENT_MASK = SHADE_MASK | BOUNDARY_MASK;
const uint COMPOSITED_MASK = ((1u << uint(CHANNELS)) - 1u) & ~MIP_MASK;

vec4 texel(vec3 tc) {
  // An explicit level: compute shaders have no derivatives to choose one.
  return textureLod(volume, tc * brickScale + brickOffset, 0.0f);
}

vec3 tcToWorld(vec3 tc) {
  return vec3(tc.x * 2.0f * halfSize.x - halfSize.x, halfSize.y - tc.y * 2.0f * halfSize.y,
              halfSize.z - tc.z * 2.0f * halfSize.z);
}

// Ray parameter where the ray leaves the world-space box of corners a, b.
float exitOf(vec3 origin, vec3 invDir, vec3 a, vec3 b) {
  vec3 t0 = (a - origin) * invDir;
  vec3 t1 = (b - origin) * invDir;
  vec3 hi = max(t0, t1);
  return min(hi.x, min(hi.y, hi.z));
}

vec4 slots[SLOTS];

// Stores the slots and ends the invocation.
void storeSlots(ivec2 pixel) {
  for (int s = 0; s < SLOTS; ++s) imageStore(slotImage, ivec3(pixel, slotBase + s), slots[s]);
}

// True when the rest of the ray cannot change the picture: every slot is
// opaque, or hidden under an opaque slot laid over it (HIDERS_OF(s): the
// slots blended over slot s later). A MIP slot needs the whole ray unless
// hidden.
bool allOpaque() {
  uint opaque = 0u;
  for (int s = 0; s < SLOTS; ++s) {
    if (slots[s].a > 0.995f && (MIP_SLOTS & (1u << uint(s))) == 0u) opaque |= 1u << uint(s);
  }
  bool finished = true;
  for (int s = 0; s < SLOTS; ++s) {
    finished = finished && ((opaque & ((1u << uint(s)) | HIDERS_OF(s))) != 0u);
  }
  return finished;
}

void main() {
  ivec2 pixel = ivec2(gl_GlobalInvocationID.xy);
  if (pixel.x >= imageSize.x || pixel.y >= imageSize.y) return;
  // The first brick starts the slots, so they are never cleared.
  for (int s = 0; s < SLOTS; ++s) {
    slots[s] = firstBrick != 0 ? vec4(0.0f) : imageLoad(slotImage, ivec3(pixel, slotBase + s));
  }
  if (firstBrick != 0) {
    for (int c = 0; c < CHANNELS; ++c) {
      if (channelHas(MIP_MASK, c)) slots[SLOT_OF(c)].r = -1.0f;
    }
  }
  if (allOpaque()) return;  // nearer bricks already hid the rest
  ivec2 framePixel = pixel + pixelOffset;
  vec2 ndc = vec2((float(framePixel.x) + 0.5f) / float(frameSize.x) * 2.0f - 1.0f,
                  1.0f - (float(framePixel.y) + 0.5f) / float(frameSize.y) * 2.0f);
  vec4 p0 = inverseViewProjection * vec4(ndc, -1.0f, 1.0f);
  vec4 p1 = inverseViewProjection * vec4(ndc, 1.0f, 1.0f);
  vec3 origin = p0.xyz / p0.w;
  vec3 dir = normalize(p1.xyz / p1.w - origin);
  vec3 invDir = 1.0f / dir;

  // Whole-volume entry and exit: sample positions are fixed by these, so
  // bricks and skipping never move a sample.
  vec3 t0 = (-halfSize - origin) * invDir;
  vec3 t1 = (halfSize - origin) * invDir;
  vec3 lo = min(t0, t1);
  vec3 hi = max(t0, t1);
  float tNear = max(max(lo.x, max(lo.y, lo.z)), 0.0f);
  float tFar = min(hi.x, min(hi.y, hi.z));
  if (tFar <= tNear) {
    storeSlots(pixel);
    return;
  }
  // The brick's part of the ray.
  vec3 bw0 = tcToWorld(brickMin);
  vec3 bw1 = tcToWorld(brickMax);
  vec3 bt0 = (min(bw0, bw1) - origin) * invDir;
  vec3 bt1 = (max(bw0, bw1) - origin) * invDir;
  vec3 blo = min(bt0, bt1);
  vec3 bhi = max(bt0, bt1);
  float segNear = max(tNear, max(blo.x, max(blo.y, blo.z)));
  float segFar = min(tFar, min(bhi.x, min(bhi.y, bhi.z)));
  if (segFar <= segNear) {
    storeSlots(pixel);
    return;
  }

  float stepLength = voxelStep(dir, spacing) / sampleRate;
  float exponent = stepLength / opacitySpacing;
  float jitter = jitterOn != 0 ? pixelJitter(uint(framePixel.x), uint(framePixel.y), frameIndex) : 0.5f;
  float k = max(ceil((segNear - tNear) / stepLength - jitter), 0.0f);
  float tEnd = 1e30f;
#if SEGMENTED
  // This part of the ray: from the surface before it to the one after.
  if (part > 0) {
    float tBegin = imageLoad(surfaceT, ivec3(pixel, part - 1)).r;
    // No surface there (nothing more to split), or hidden by what is in front.
    if (tBegin >= 1e29f || imageLoad(frameSoFar, pixel).a > 0.995f) {
      storeSlots(pixel);
      return;
    }
    k = max(k, ceil((tBegin - tNear) / stepLength - jitter));
  }
  if (part < surfaceCount) tEnd = imageLoad(surfaceT, ivec3(pixel, part)).r;
#endif
  vec3 texStep = 1.0f / extent;
  // Texture coordinates are affine in t: tc = tcOrigin + t · tcDir.
  vec3 tcOrigin = vec3((origin.x + halfSize.x) / (2.0f * halfSize.x),
                       (halfSize.y - origin.y) / (2.0f * halfSize.y),
                       (halfSize.z - origin.z) / (2.0f * halfSize.z));
  vec3 tcDir = vec3(dir.x, -dir.y, -dir.z) / (2.0f * halfSize);

  for (;; k += 1.0f) {
    float t = tNear + (k + jitter) * stepLength;
    if (t > segFar || t >= tEnd) break;
    vec3 tc = tcOrigin + t * tcDir;
    // Ownership is half-open so a sample on a brick face is drawn once.
    if (any(lessThan(tc, brickMin)) || any(greaterThanEqual(tc, brickMax))) {
      if (t >= segFar - 1e-6f) break;
      continue;
    }
    uint occupied = 0xffu;
    if (SKIPPING != 0) {
      vec3 cell = floor((tc - blockOrigin) / blockSize);
      occupied = texelFetch(occupancy, ivec3(cell), 0).r;
      if (occupied == 0u) {
        vec3 a = tcToWorld(blockOrigin + cell * blockSize);
        vec3 b = tcToWorld(blockOrigin + (cell + 1.0f) * blockSize);
        float tExit = exitOf(origin, invDir, min(a, b), max(a, b));
        k = max(k, ceil((tExit - tNear) / stepLength - jitter) - 1.0f);
        continue;
      }
    }
    vec4 s = texel(tc);
    float v[CHANNELS];
    float w[CHANNELS];
    bool anyGradient = false;
    for (int c = 0; c < CHANNELS; ++c) {
      v[c] = s[COMP_OF(c)] * valueMaps[c].x + valueMaps[c].y;
      w[c] = 0.0f;
      if (!channelHas(occupied, c)) continue;  // nothing of c here
      if (channelHas(MIP_MASK, c)) {
        if (v[c] >= tfs[c].low && v[c] <= tfs[c].high)
          slots[SLOT_OF(c)].r = max(slots[SLOT_OF(c)].r, v[c]);
        continue;
      }
      w[c] = tentRamp(v[c], tfs[c]);
      if (channelHas(GAMMA_MASK, c)) w[c] = pow(w[c], tfs[c].gammaInv);
      if (channelHas(GRADIENT_MASK, c) && w[c] > 0.0f) anyGradient = true;
    }
    if (COMPOSITED_MASK == 0u) continue;
    // Central differences of every channel at once: six fetches, only
    // when a shaded or boundary channel is visible at this sample.
    vec4 gx = vec4(0.0f), gy = vec4(0.0f), gz = vec4(0.0f);
    if (GRADIENT_MASK != 0u && anyGradient) {
      gx = (texel(tc + vec3(texStep.x, 0, 0)) - texel(tc - vec3(texStep.x, 0, 0))) /
           (2.0f * spacing.x);
      gy = -(texel(tc + vec3(0, texStep.y, 0)) - texel(tc - vec3(0, texStep.y, 0))) /
           (2.0f * spacing.y);
      gz = -(texel(tc + vec3(0, 0, texStep.z)) - texel(tc - vec3(0, 0, texStep.z))) /
           (2.0f * spacing.z);
    }
    float depth = 0.0f;
    if (DEPTH_CUE != 0) depth = -dot(viewDepthRow, vec4(origin + t * dir, 1.0f));
    vec3 mixColor = vec3(0.0f);
    float opacitySum = 0.0f;
    float transparency = 1.0f;
    for (int c = 0; c < CHANNELS; ++c) {
      if (channelHas(MIP_MASK, c) || w[c] <= 0.0f) continue;
      vec3 grad = vec3(0.0f);
      if (channelHas(GRADIENT_MASK, c)) {
        grad = vec3(gx[COMP_OF(c)], gy[COMP_OF(c)], gz[COMP_OF(c)]) * valueMaps[c].x;
      }
      float b = 1.0f;
      if (channelHas(BOUNDARY_MASK, c)) b = boundaryWeight(length(grad) * minSpacing, tfs[c]);
      float a = sampleOpacity(w[c], b, exponent, tfs[c]);
      if (a <= 0.0f) continue;
      vec3 col = tfs[c].color * w[c];
      if (channelHas(SHADE_MASK, c)) col = shadeColor(col, grad, dir, tfs[c]);
      if (DEPTH_CUE != 0) col = depthCue(col, depth, depthFront, depthBack, depthCueScale, background);
      if (SLOT_OF(c) == MIXED_SLOT) {
        mixColor += col * a;
        opacitySum += a;
        transparency *= 1.0f - a;
      } else if (slots[SLOT_OF(c)].a <= 0.995f) {  // an opaque slot has ended
        vec4 dst = slots[SLOT_OF(c)];
        slots[SLOT_OF(c)] = vec4(dst.rgb + (1.0f - dst.a) * col * a, dst.a + (1.0f - dst.a) * a);
      }
    }
    if (MIXED_SLOT >= 0 && opacitySum > 0.0f && slots[max(MIXED_SLOT, 0)].a <= 0.995f) {
      vec4 dst = slots[max(MIXED_SLOT, 0)];
      float sampleAlpha = 1.0f - transparency;
      slots[max(MIXED_SLOT, 0)] = vec4(dst.rgb + (1.0f - dst.a) * mixColor / opacitySum * sampleAlpha,
                                       dst.a + (1.0f - dst.a) * sampleAlpha);
    }
    if (allOpaque()) break;
  }
  storeSlots(pixel);
}
