// readback.comp - copies every GPU struct field by field into a flat uint buffer, so that
// tests/gpu/test_gpu_types.c can check that C and GLSL agree on each field's place (std430).
// Binding i (0..13) holds two elements of the i-th struct of FS_GPU_STRUCT_LIST, 14..19 those of
// FS_GPU_TEXEL_STRUCT_LIST (texel buffers in every variant, as the trace pass reads them); binding 20
// (RB_OUT) the output.
#version 460
#extension GL_GOOGLE_include_directive : require
#include "fs_gpu_types.h"

layout(local_size_x = 1) in;

// FS_READBACK_UBO: the same structs read through std140 uniform blocks, the layout the trace_ubo
// variant of the trace pass uses.
// FS_READBACK_TEXEL: through RGBA32UI texel buffers and the generated fs_gpu_fetch_T accessors, the
// path of the trace_texel variant.
#if defined(FS_READBACK_TEXEL)
#define RB_BUFFER(T, FIELDS) layout(binding = RB_##T) uniform usamplerBuffer tb_##T;
#elif defined(FS_READBACK_UBO)
#define RB_BUFFER(T, FIELDS) layout(std140, binding = RB_##T) uniform Buf_##T { T in_##T[2]; };
#else
#define RB_BUFFER(T, FIELDS) layout(std430, binding = RB_##T) readonly buffer Buf_##T { T in_##T[]; };
#endif
const int RB_fs_gpu_polytope = 0;
const int RB_fs_gpu_facet = 1;
const int RB_fs_gpu_door = 2;
const int RB_fs_gpu_edge = 3;
const int RB_fs_gpu_object = 4;
const int RB_fs_gpu_tri = 5;
const int RB_fs_gpu_material = 6;
const int RB_fs_gpu_light = 7;
const int RB_fs_gpu_path_range = 8;
const int RB_fs_gpu_path = 9;
const int RB_fs_gpu_walk_door = 10;
const int RB_fs_gpu_dyn_sphere = 11;
const int RB_fs_gpu_params = 12;
const int RB_fs_gpu_sky = 13;
const int RB_fs_gpu_bvh_node = 14;
const int RB_fs_gpu_instance = 15;
const int RB_fs_gpu_tex_level = 16;
const int RB_fs_gpu_texel = 17;
const int RB_fs_gpu_tri_uv = 18;
const int RB_fs_gpu_facet_uv = 19;
const int RB_OUT = 20;
FS_GPU_STRUCT_LIST(RB_BUFFER)
#define RB_TEXEL_BUFFER(T, FIELDS) layout(binding = RB_##T) uniform usamplerBuffer tb_##T;
FS_GPU_TEXEL_STRUCT_LIST(RB_TEXEL_BUFFER)
layout(std430, binding = RB_OUT) writeonly buffer Out { uint out_words[]; };

uint k = 0;
#define RB_FS_VEC4(v) out_words[k++] = floatBitsToUint(v.x); out_words[k++] = floatBitsToUint(v.y); \
                      out_words[k++] = floatBitsToUint(v.z); out_words[k++] = floatBitsToUint(v.w);
#define RB_FS_UINT(v) out_words[k++] = v;
#define RB_FS_FLOAT(v) out_words[k++] = floatBitsToUint(v);
#define RB_FIELD(type, name) RB_##type(s.name)
#ifdef FS_READBACK_TEXEL
#define RB_STRUCT(T, FIELDS) for (int e = 0; e < 2; e++) { T s = fs_gpu_fetch_##T(tb_##T, uint(e)); FIELDS(RB_FIELD) }
#else
#define RB_STRUCT(T, FIELDS) for (int e = 0; e < 2; e++) { T s = in_##T[e]; FIELDS(RB_FIELD) }
#endif

void main()
{
    FS_GPU_STRUCT_LIST(RB_STRUCT)
#define RB_TEXEL_STRUCT(T, FIELDS) for (int e = 0; e < 2; e++) { T s = fs_gpu_fetch_##T(tb_##T, uint(e)); FIELDS(RB_FIELD) }
    FS_GPU_TEXEL_STRUCT_LIST(RB_TEXEL_STRUCT)
}
