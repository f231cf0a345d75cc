// present.comp - the HUD pass of engine/gpu/fs_gpu_present.c. The picture itself is scaled by
// vkCmdBlitImage (linear filter, into an sRGB image); this pass computes only the pixels of the
// overlay's boxes (HUD band, text, guides' names): the same bilinear sample of the traced picture in
// linear light, then the overlay applied as c * keep + add, sRGB encoded as fs_linear_to_srgb8 does
// and packed in the output image's byte order; the boxes are then copied into the output image. One
// invocation per box pixel.
// What covers each box pixel (which rectangles in which order, a glyph or its shadow) is worked out
// by the presenter from the font's bits and comes in as one class per pixel: an index into a palette
// of (keep, add). A first version walked every rectangle and every text per pixel with integer
// division and per-lane uniform-buffer reads; on lavapipe that pass cost about 0.4 us per pixel, as
// much as the trace itself for the two HUD bands of a 1280x720 window.
#version 450
layout(local_size_x = 64) in;

#define BOXES_MAX 128u  // PRESENT_MAX_BOXES in fs_gpu_present.c
#define PAL_MAX 1024u   // PRESENT_MAX_PALETTE
// Uniform and texel buffers, not storage buffers: lavapipe loads storage buffers lane by lane.
layout(set = 0, binding = 0) uniform samplerBuffer src;                     // the trace's colour (RGBA32F view)
layout(std430, set = 0, binding = 1) writeonly buffer Dst { uint dst[]; };  // box pixels, packed 8-bit
// Header: 0 traced width, 1 traced height, 2 output width, 3 output height; 4 flags (1: BGRA byte
// order, 2: a traced picture, else the background), 5 boxes, 6 box pixels in all; 8-10 background
// rgb (floats). Per box two uvec4: (x, y, w, h), (first pixel, 1/w as float bits, 0, 0).
layout(std140, set = 0, binding = 2) uniform Ov {
    uvec4 hdr[3];
    uvec4 box[2u * BOXES_MAX];
    vec4 pal[PAL_MAX];  // keep, add r, add g, add b (linear)
};
layout(set = 0, binding = 3) uniform usamplerBuffer cls;  // per box pixel: palette index (R16_UINT view)

float srgb(float v)
{
    if (!(v > 0.0)) return 0.0;
    if (v >= 1.0) return 255.0;
    float s = v <= 0.0031308 ? 12.92 * v : 1.055 * pow(v, 1.0 / 2.4) - 0.055;
    return roundEven(s * 255.0);
}

void main()
{
    uint idx = gl_GlobalInvocationID.x;
    if (idx >= hdr[1].z) return;
    uint nb = hdr[1].y, b = 0u;
    while (b + 1u < nb && idx >= box[2u * (b + 1u) + 1u].x) b++;
    uvec4 bx = box[2u * b];
    uint local = idx - box[2u * b + 1u].x;
    // local / w by the reciprocal, corrected: exact for any box that fits in a window
    uint ly = uint(float(local) * uintBitsToFloat(box[2u * b + 1u].y));
    if (ly * bx.z > local) ly--;
    if ((ly + 1u) * bx.z <= local) ly++;
    uint lx = local - ly * bx.z;
    int px = int(bx.x + lx), py = int(bx.y + ly);
    uint rw = hdr[0].x, rh = hdr[0].y, ww = hdr[0].z, wh = hdr[0].w, flags = hdr[1].x;
    vec3 c = uintBitsToFloat(hdr[2].xyz);
    if ((flags & 2u) != 0u) {
        // the blit's linear filter: output pixel centre mapped into the traced picture, clamped
        float fx = clamp((float(px) + 0.5) * float(rw) / float(ww) - 0.5, 0.0, float(rw - 1u));
        float fy = clamp((float(py) + 0.5) * float(rh) / float(wh) - 0.5, 0.0, float(rh - 1u));
        uint x0 = uint(fx), y0 = uint(fy);
        uint x1 = min(x0 + 1u, rw - 1u), y1 = min(y0 + 1u, rh - 1u);
        float ax = fx - float(x0), ay = fy - float(y0);
        vec3 c00 = texelFetch(src, int(y0 * rw + x0)).rgb, c10 = texelFetch(src, int(y0 * rw + x1)).rgb;
        vec3 c01 = texelFetch(src, int(y1 * rw + x0)).rgb, c11 = texelFetch(src, int(y1 * rw + x1)).rgb;
        c = mix(mix(c00, c10, ax), mix(c01, c11, ax), ay);
    }
    vec4 p = pal[min(texelFetch(cls, int(idx)).r, PAL_MAX - 1u)];
    c = p.x == 0.0 ? p.yzw : c * p.x + p.yzw; // a glyph replaces the picture, whatever it holds
    uint r8 = uint(srgb(c.r)), g8 = uint(srgb(c.g)), b8 = uint(srgb(c.b));
    dst[idx] = (flags & 1u) != 0u ? (b8 | (g8 << 8) | (r8 << 16) | (255u << 24)) : (r8 | (g8 << 8) | (b8 << 16) | (255u << 24));
}
