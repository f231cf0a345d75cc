// readback.comp - copies every GPU struct field by field into a flat uint buffer, so that
// tests/gpu/test_gpu_types.c can check that C and GLSL agree on each field's place (std430).
// Binding RB (FS_GPU_STRUCTS in fs_gpu_types.h) holds two elements of its struct, read the way its
// READ column says (TEXEL: texel buffers in every variant, as the trace pass reads them); binding
// FS_GPU_NSTRUCTS the output.
#version 460
#extension GL_GOOGLE_include_directive : require
#include "fs_gpu_types.h"

layout(local_size_x = 1) in;

// FS_READBACK_UBO: the same structs read through std140 uniform blocks, the layout the trace_ubo
// variant of the trace pass uses.
// FS_READBACK_TEXEL: through RGBA32UI texel buffers and the generated fs_gpu_fetch_T accessors, the
// path of the trace_texel variant.
#if defined(FS_READBACK_TEXEL)
#define RB_BUFFER_ANY(T, RB) RB_BUFFER_TEXEL(T, RB)
#elif defined(FS_READBACK_UBO)
#define RB_BUFFER_ANY(T, RB) layout(std140, binding = RB) uniform Buf_##T { T in_##T[2]; };
#else
#define RB_BUFFER_ANY(T, RB) layout(std430, binding = RB) readonly buffer Buf_##T { T in_##T[]; };
#endif
#define RB_BUFFER_TEXEL(T, RB) layout(binding = RB) uniform usamplerBuffer tb_##T;
#define RB_BUFFER(T, FIELDS, RB, READ) RB_BUFFER_##READ(T, RB)
FS_GPU_STRUCTS(RB_BUFFER)
layout(std430, binding = FS_GPU_NSTRUCTS) writeonly buffer Out { uint out_words[]; };

uint k = 0;
#define RB_FS_VEC4(v) out_words[k++] = floatBitsToUint(v.x); out_words[k++] = floatBitsToUint(v.y); \
                      out_words[k++] = floatBitsToUint(v.z); out_words[k++] = floatBitsToUint(v.w);
#define RB_FS_UINT(v) out_words[k++] = v;
#define RB_FS_FLOAT(v) out_words[k++] = floatBitsToUint(v);
#define RB_FIELD(type, name) RB_##type(s.name)
#ifdef FS_READBACK_TEXEL
#define RB_LOAD_ANY(T, e) fs_gpu_fetch_##T(tb_##T, uint(e))
#else
#define RB_LOAD_ANY(T, e) in_##T[e]
#endif
#define RB_LOAD_TEXEL(T, e) fs_gpu_fetch_##T(tb_##T, uint(e))
#define RB_STRUCT(T, FIELDS, RB, READ) for (int e = 0; e < 2; e++) { T s = RB_LOAD_##READ(T, e); FIELDS(RB_FIELD) }

void main()
{
    FS_GPU_STRUCTS(RB_STRUCT)
}
