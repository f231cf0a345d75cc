// present.comp - the HUD pass of engine/gpu/fs_gpu_present.c. The picture itself is scaled by
// vkCmdBlitImage (linear filter, into an sRGB image); this pass computes only the pixels of the
// overlay's boxes (HUD band, text, guides' names): the same bilinear sample of the traced picture in
// linear light, then the translucent rectangles and the 5x7 bitmap text at output resolution, sRGB
// encoded as fs_linear_to_srgb8 does and packed in the output image's byte order; the boxes are then
// copied into the output image. One invocation per box pixel.
#version 450
layout(local_size_x = 64) in;

#define OV_VEC4 1539   // PRESENT_OV_WORDS / 4 in fs_gpu_present.c
// Uniform and texel buffers, not storage buffers: lavapipe loads storage buffers lane by lane, which
// made this small pass cost half as much as the trace itself.
layout(set = 0, binding = 0) uniform samplerBuffer src;                     // the trace's colour (RGBA32F view)
layout(std430, set = 0, binding = 1) writeonly buffer Dst { uint dst[]; };  // box pixels, packed 8-bit
layout(std140, set = 0, binding = 2) uniform Ov { uvec4 ov4[OV_VEC4]; };    // header, boxes, rects, texts, chars
layout(std140, set = 0, binding = 3) uniform Font { uvec4 font4[64]; };     // 128 glyphs x 2 words
#define ov(i) ov4[(i) >> 2][(i) & 3u]
#define font(i) font4[(i) >> 2][(i) & 3u]

// Overlay layout (fs_gpu_present.c writes it). Header of 12 words: 0 traced width, 1 traced height,
// 2 output width, 3 output height, 4 flags (1: BGRA byte order, 2: a traced picture, else the
// background), 5 rects, 6 texts, 7 boxes, 8-10 background rgb (floats), 11 box pixels in all.
// Then BOXES_MAX boxes of 8 words (x y w h, first pixel), then per rect 8 words (x0 y0 x1 y1 as ints,
// r g b alpha as floats), per text 8 words (x y as ints, scale | shadow << 8, first char word, char
// count, r g b as floats), then one word per character (ASCII).
#define HDR 12u
#define BOXES_MAX 128u

float srgb(float v)
{
    if (!(v > 0.0)) return 0.0;
    if (v >= 1.0) return 255.0;
    float s = v <= 0.0031308 ? 12.92 * v : 1.055 * pow(v, 1.0 / 2.4) - 0.055;
    return roundEven(s * 255.0);
}

bool glyph_on(uint t, int lx, int ly)
{
    int scale = int(ov(t + 2u) & 0xffu);
    int n = int(ov(t + 4u));
    if (lx < 0 || ly < 0 || ly >= 7 * scale || lx >= n * 6 * scale) return false;
    int ci = lx / (6 * scale);
    int col = (lx - ci * 6 * scale) / scale;
    if (col >= 5) return false;
    int row = ly / scale;
    uint c = ov(ov(t + 3u) + uint(ci)) & 127u;
    uint word = font(2u * c + uint(row / 4));
    uint bits = (word >> (8u * uint(row % 4))) & 0xffu;
    return (bits & (1u << uint(4 - col))) != 0u;
}

void main()
{
    uint idx = gl_GlobalInvocationID.x;
    if (idx >= ov(11)) return;
    uint nb = ov(7), b = 0u;
    while (b + 1u < nb && idx >= ov(HDR + 8u * (b + 1u) + 4u)) b++;
    uint bw = ov(HDR + 8u * b + 2u), local = idx - ov(HDR + 8u * b + 4u);
    int px = int(ov(HDR + 8u * b)) + int(local % bw), py = int(ov(HDR + 8u * b + 1u)) + int(local / bw);
    uint rw = ov(0), rh = ov(1), ww = ov(2), wh = ov(3), flags = ov(4);
    vec3 c = vec3(uintBitsToFloat(ov(8)), uintBitsToFloat(ov(9)), uintBitsToFloat(ov(10)));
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
    uint nr = ov(5), nt = ov(6);
    uint rects = HDR + 8u * BOXES_MAX;
    for (uint i = 0u; i < nr; i++) {
        uint r = rects + 8u * i;
        if (px >= int(ov(r)) && py >= int(ov(r + 1u)) && px < int(ov(r + 2u)) && py < int(ov(r + 3u))) {
            vec3 rgb = vec3(uintBitsToFloat(ov(r + 4u)), uintBitsToFloat(ov(r + 5u)), uintBitsToFloat(ov(r + 6u)));
            float a = uintBitsToFloat(ov(r + 7u));
            c = c * (1.0 - a) + rgb * a;
        }
    }
    for (uint i = 0u; i < nt; i++) {
        uint t = rects + 8u * nr + 8u * i;
        int lx = px - int(ov(t)), ly = py - int(ov(t + 1u));
        int scale = int(ov(t + 2u) & 0xffu);
        if ((ov(t + 2u) & 0x100u) != 0u && glyph_on(t, lx - scale, ly - scale)) c = vec3(0.0);
        if (glyph_on(t, lx, ly)) c = vec3(uintBitsToFloat(ov(t + 5u)), uintBitsToFloat(ov(t + 6u)), uintBitsToFloat(ov(t + 7u)));
    }
    uint r8 = uint(srgb(c.r)), g8 = uint(srgb(c.g)), b8 = uint(srgb(c.b));
    dst[idx] = (flags & 1u) != 0u ? (b8 | (g8 << 8) | (r8 << 16) | (255u << 24)) : (r8 | (g8 << 8) | (b8 << 16) | (255u << 24));
}
