// Ray casting of one pass: a compute shader invocation per pixel marches
// front to back through the volume, or one brick of it. Bricks are drawn
// front to back, each added under what the nearer bricks left in the pass
// image (for MIP: the running maximum in .r). Included after RayMath.glsl.
layout(local_size_x = 8, local_size_y = 8) in;

layout(rgba32f, binding = 0) uniform image2D passImage;

// CHANNELS is defined per compiled variant (1 to 4), so every loop over
// channels unrolls and each sampler is indexed by a constant: indexing a
// sampler array with a variable is several times slower on llvmpipe.
uniform sampler3D volumes[CHANNELS];
uniform ChannelTf tfs[CHANNELS];
uniform vec2 valueMaps[CHANNELS];  // normalized = stored × x + y
uniform int mip;            // 1: single-channel maximum intensity projection
uniform int firstBrick;     // 1: the pass image holds nothing yet

uniform mat4 inverseViewProjection;
uniform vec4 viewDepthRow;  // third row of the view matrix
uniform vec3 halfSize;
uniform vec3 extent;        // voxels of the whole volume
uniform vec3 spacing;
uniform float minSpacing;
uniform float sampleRate;  // samples per voxel along the ray
uniform float depthFront;
uniform float depthBack;
uniform int depthCueOn;
uniform float depthCueScale;
uniform vec3 background;
uniform int jitterOn;
uniform uint frameIndex;
uniform ivec2 imageSize;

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
uniform int skipping;

float stored(int c, vec3 tc) {
  // An explicit level: compute shaders have no derivatives to choose one.
  return textureLod(volumes[c], tc * brickScale + brickOffset, 0.0f).r;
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

void main() {
  ivec2 pixel = ivec2(gl_GlobalInvocationID.xy);
  if (pixel.x >= imageSize.x || pixel.y >= imageSize.y) return;
  // The first brick starts the pass image, so it is never cleared.
  vec4 dst = firstBrick != 0 ? vec4(mip != 0 ? -1.0f : 0.0f, 0.0f, 0.0f, 0.0f)
                             : imageLoad(passImage, pixel);
  if (mip == 0 && dst.a > 0.995f) return;  // nearer bricks already made it opaque
  vec2 ndc = vec2((float(pixel.x) + 0.5f) / float(imageSize.x) * 2.0f - 1.0f,
                  1.0f - (float(pixel.y) + 0.5f) / float(imageSize.y) * 2.0f);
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
    imageStore(passImage, pixel, dst);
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
    imageStore(passImage, pixel, dst);
    return;
  }

  float stepLength = voxelStep(dir, spacing) / sampleRate;
  float exponent = stepLength / minSpacing;
  float jitter = jitterOn != 0 ? pixelJitter(uint(pixel.x), uint(pixel.y), frameIndex) : 0.5f;
  float k = max(ceil((segNear - tNear) / stepLength - jitter), 0.0f);
  vec3 texStep = 1.0f / extent;
  // Texture coordinates are affine in t: tc = tcOrigin + t · tcDir.
  vec3 tcOrigin = vec3((origin.x + halfSize.x) / (2.0f * halfSize.x),
                       (halfSize.y - origin.y) / (2.0f * halfSize.y),
                       (halfSize.z - origin.z) / (2.0f * halfSize.z));
  vec3 tcDir = vec3(dir.x, -dir.y, -dir.z) / (2.0f * halfSize);

  vec3 color = vec3(0.0f);
  float alpha = dst.a;  // so early termination sees the nearer bricks
  float maxValue = -1.0f;
  for (;; k += 1.0f) {
    float t = tNear + (k + jitter) * stepLength;
    if (t > segFar) break;
    vec3 p = origin + t * dir;
    vec3 tc = tcOrigin + t * tcDir;
    // Ownership is half-open so a sample on a brick face is drawn once.
    if (any(lessThan(tc, brickMin)) || any(greaterThanEqual(tc, brickMax))) {
      if (t >= segFar - 1e-6f) break;
      continue;
    }
    uint occupied = 0xffu;
    if (skipping != 0) {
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
    if (mip != 0) {
      float v = stored(0, tc) * valueMaps[0].x + valueMaps[0].y;
      if (v >= tfs[0].low && v <= tfs[0].high) maxValue = max(maxValue, v);
      continue;
    }
    vec3 sampleColor = vec3(0.0f);
    float opacitySum = 0.0f;
    float transparency = 1.0f;
    for (int c = 0; c < CHANNELS; ++c) {
      if ((occupied & (1u << uint(c))) == 0u) continue;  // nothing of c here
      float v = stored(c, tc) * valueMaps[c].x + valueMaps[c].y;
      float w = tentWeight(v, tfs[c]);
      if (w <= 0.0f) continue;
      float sc = valueMaps[c].x;
      // Gradients cost six samples: only when shading or boundaries need them.
      vec3 grad = vec3(0.0f);
      if (tfs[c].shading != 0 || tfs[c].boundary > 0.0f) {
        grad = vec3((stored(c, tc + vec3(texStep.x, 0, 0)) - stored(c, tc - vec3(texStep.x, 0, 0))) *
                        sc / (2.0f * spacing.x),
                    -(stored(c, tc + vec3(0, texStep.y, 0)) - stored(c, tc - vec3(0, texStep.y, 0))) *
                        sc / (2.0f * spacing.y),
                    -(stored(c, tc + vec3(0, 0, texStep.z)) - stored(c, tc - vec3(0, 0, texStep.z))) *
                        sc / (2.0f * spacing.z));
      }
      float b = boundaryWeight(length(grad) * minSpacing, tfs[c]);
      float a = sampleOpacity(w, b, exponent, tfs[c]);
      if (a <= 0.0f) continue;
      vec3 col = shadeColor(tfs[c].color * w, grad, dir, tfs[c]);
      if (depthCueOn != 0) {
        float depth = -dot(viewDepthRow, vec4(p, 1.0f));
        col = depthCue(col, depth, depthFront, depthBack, depthCueScale, background);
      }
      sampleColor += col * a;
      opacitySum += a;
      transparency *= 1.0f - a;
    }
    if (opacitySum <= 0.0f) continue;
    float sampleAlpha = 1.0f - transparency;
    color += (1.0f - alpha) * sampleColor / opacitySum * sampleAlpha;
    alpha += (1.0f - alpha) * sampleAlpha;
    if (alpha > 0.995f) break;
  }

  if (mip != 0) {
    dst.r = max(dst.r, maxValue);
  } else {
    dst = vec4(dst.rgb + color, alpha);
  }
  imageStore(passImage, pixel, dst);
}
