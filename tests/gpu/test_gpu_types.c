/* test_gpu_types.c - C and GLSL agree on every GPU struct: shaders/readback.comp copies each field of
 * two elements of each struct of FS_GPU_STRUCTS into a flat word buffer; here the same field lists
 * fill the structs with distinct values and predict the words. A field at a different offset on the
 * two sides shows up as a wrong word naming the struct and field. Also: a trivial dispatch works and
 * validation stays silent through teardown. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fs_gpu_local.h"
#include "fs_readback_comp.h"
#include "fs_readback_ubo_comp.h"
#include "fs_readback_texel_comp.h"
#include "fs_test.h"

#define NSTRUCTS FS_GPU_NSTRUCTS /* FS_GPU_STRUCTS: the READ = ANY ones, then the TEXEL ones */
#define TYPES_ONE_TEXEL +1
#define TYPES_ONE_ANY
#define TYPES_COUNT_TEXEL(T, FIELDS, RB, READ) TYPES_ONE_##READ
#define NTEXEL_ONLY (0 FS_GPU_STRUCTS(TYPES_COUNT_TEXEL)) /* the last ones: texel buffers in every variant */
#define MAX_WORDS 4096

typedef struct expect {
    uint32_t word;
    const char *structname, *field;
    int element;
} expect;
static expect g_expect[MAX_WORDS];
static uint32_t g_k;

static uint32_t next_word(const char *s, const char *f, int e, int is_float)
{
    uint32_t k = g_k;
    uint32_t w;
    if (is_float) {
        float v = 1.0f + (float)k * 0.5f;
        memcpy(&w, &v, 4);
    } else w = 0xA5000000u + k;
    g_expect[k] = (expect){ w, s, f, e };
    g_k++;
    return w;
}
static float as_float(uint32_t w)
{
    float v;
    memcpy(&v, &w, 4);
    return v;
}

#define FILL_FS_VEC4(v, S, F, E)           \
    v.x = as_float(next_word(S, F, E, 1)); \
    v.y = as_float(next_word(S, F, E, 1)); \
    v.z = as_float(next_word(S, F, E, 1)); \
    v.w = as_float(next_word(S, F, E, 1));
#define FILL_FS_UINT(v, S, F, E) v = next_word(S, F, E, 0);
#define FILL_FS_FLOAT(v, S, F, E) v = as_float(next_word(S, F, E, 1));
#define FILL_FIELD(type, name) FILL_##type(s[e].name, sname, #name, e)
#define FILL_STRUCT(T, FIELDS, RB, READ)                   \
    static T T##_data[2];                                  \
    {                                                      \
        T *s = T##_data;                                   \
        const char *sname = #T;                            \
        for (int e = 0; e < 2; e++) { FIELDS(FILL_FIELD) } \
    }

int main(void)
{
    fs_error err = { 0 };
    fs_gpu *g = NULL;
    fs_status st = fs_gpu_create(NULL, &g, &err);
    if (st != FS_OK) {
        char msg[1024];
        fs_error_format(&err, msg, sizeof msg);
        fprintf(stderr, "fs_gpu_create: %s\n", msg);
        return 1;
    }
    printf("device: %s (%s)\n", g->info.name, fs_gpu_device_type_name(g->info.type));

    FS_GPU_STRUCTS(FILL_STRUCT)
    const void *data[NSTRUCTS];
    size_t sizes[NSTRUCTS];
    int si = 0;
#define COLLECT(T, FIELDS, RB, READ) \
    data[si] = T##_data;             \
    sizes[si] = sizeof T##_data;     \
    si++;
    FS_GPU_STRUCTS(COLLECT)
#undef COLLECT
    CHECK_EQ_INT(si, NSTRUCTS);

    for (int variant = 0; variant < 3; variant++) {
        /* the three ways the trace pass reads the scene: std430 storage buffers, std140 uniform
         * buffers, RGBA32UI texel buffers through the generated fs_gpu_fetch_T accessors */
        static const char *names[3] = { "std430 storage", "std140 uniform", "texel accessors" };
        static const VkDescriptorType in_type[3] = { VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER,
                                                     VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER };
        const char *vname = names[variant];
        VkDescriptorType types[NSTRUCTS + 1];
        for (int i = 0; i <= NSTRUCTS; i++)
            types[i] = i == NSTRUCTS                 ? VK_DESCRIPTOR_TYPE_STORAGE_BUFFER
                       : i >= NSTRUCTS - NTEXEL_ONLY ? VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER
                                                     : in_type[variant];
        fs_vk_program prog;
        fs_vk_buffer bufs[NSTRUCTS + 1];
        memset(bufs, 0, sizeof bufs);
        const uint32_t *code = variant == 0 ? fs_readback_comp : variant == 1 ? fs_readback_ubo_comp
                                                                              : fs_readback_texel_comp;
        size_t code_size = variant == 0 ? sizeof fs_readback_comp : variant == 1 ? sizeof fs_readback_ubo_comp
                                                                                 : sizeof fs_readback_texel_comp;
        CHECK(fs_vk_program_create(g, code, code_size, NSTRUCTS + 1, types, &prog, &err) == FS_OK);
        for (int i = 0; i < NSTRUCTS; i++) {
            CHECK(fs_vk_buffer_create(g, sizes[i], VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, FS_MEM_DEVICE, &bufs[i], &err) == FS_OK);
            CHECK(fs_vk_buffer_upload(g, &bufs[i], data[i], sizes[i], &err) == FS_OK);
            if (variant == 2 || i >= NSTRUCTS - NTEXEL_ONLY) CHECK(fs_vk_buffer_make_view(g, &bufs[i], &err) == FS_OK);
        }
        CHECK(fs_vk_buffer_create(g, MAX_WORDS * 4, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, FS_MEM_DEVICE, &bufs[NSTRUCTS], &err) == FS_OK);
        uint32_t *zero = calloc(MAX_WORDS, 4);
        CHECK(fs_vk_buffer_upload(g, &bufs[NSTRUCTS], zero, MAX_WORDS * 4, &err) == FS_OK);
        const fs_vk_buffer *bp[NSTRUCTS + 1];
        for (int i = 0; i <= NSTRUCTS; i++) bp[i] = &bufs[i];
        fs_vk_bindings b;
        CHECK(fs_vk_bindings_create(g, &prog, bp, &b, &err) == FS_OK);
        double ms = -1;
        CHECK(fs_vk_dispatch(g, &prog, &b, 1, 1, 1, &ms, &err) == FS_OK);
        uint32_t *out = calloc(MAX_WORDS, 4);
        CHECK(fs_vk_buffer_download(g, &bufs[NSTRUCTS], out, MAX_WORDS * 4, &err) == FS_OK);

        int bad = 0;
        for (uint32_t k = 0; k < g_k; k++)
            if (out[k] != g_expect[k].word) {
                if (bad++ < 20)
                    fprintf(stderr, "word %u: %s[%d].%s: GPU read 0x%08x, C wrote 0x%08x\n", k, g_expect[k].structname,
                            g_expect[k].element, g_expect[k].field, out[k], g_expect[k].word);
            }
        CHECK_EQ_INT(bad, 0);
        CHECK(out[g_k] == 0); /* nothing past the last field */
        printf("readback (%s): %u words over %d structs x 2 elements, %d mismatches, dispatch %.3f ms\n", vname, g_k, NSTRUCTS, bad, ms);

        fs_vk_bindings_destroy(g, &b);
        for (int i = 0; i <= NSTRUCTS; i++) fs_vk_buffer_destroy(g, &bufs[i]);
        fs_vk_program_destroy(g, &prog);
        free(zero);
        free(out);
    }
    fs_gpu_destroy(g);
    uint32_t msgs = fs_gpu_validation_message_count();
    printf("validation messages: %u\n", msgs);
    CHECK_EQ_INT(msgs, 0);
    return TEST_RESULT();
}
