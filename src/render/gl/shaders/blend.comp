// Combines one finished slot of the slot image (see raycast.comp) into the
// frame's accumulation image: over (layered) or added (composite, MIP),
// converting a MIP slot's maximum into a colour through the channel's
// transfer function. Included after RayMath.glsl.
layout(local_size_x = 8, local_size_y = 8) in;

layout(rgba32f, binding = 0) uniform image2DArray slotImage;
uniform int layer;
layout(rgba32f, binding = 1) uniform image2D accum;
uniform int mip;
uniform int blendAdd;
uniform int firstPass;  // 1: the accumulation image holds nothing yet
uniform ChannelTf tf;
uniform ivec2 imageSize;

void main() {
  ivec2 pixel = ivec2(gl_GlobalInvocationID.xy);
  if (pixel.x >= imageSize.x || pixel.y >= imageSize.y) return;
  vec4 src = imageLoad(slotImage, ivec3(pixel, layer));
  if (mip != 0) src = mipSample(src.r, tf);
  vec4 dst = firstPass != 0 ? vec4(0.0f) : imageLoad(accum, pixel);
  dst = blendPass(dst, src, blendAdd != 0);
  imageStore(accum, pixel, dst);
}
