/* test_gpu_params_index.c - no access to the trace pass's frame parameters (the uniform buffer at
 * set 0, binding 0) has a constant offset, in every build of shaders/trace.comp. lavapipe (Mesa
 * 22.3) "inlines" a uniform-buffer word into a shader when an if or loop condition depends only on
 * constant-offset loads of it, and then rebuilds the shader at every dispatch; a bug there bakes in
 * the word at offset 0 (the camera's x), so each frame whose camera moved was a full LLVM compile of
 * the trace pass (docs/streaming.md "Shader rebuilds on lavapipe"). trace.comp therefore reads P at
 * a run-time index (P_slot[gl_WorkGroupID.z], always 0). The rebuilds cannot be seen through Vulkan
 * (only as time), so this checks the SPIR-V the engine embeds: every access chain from the params
 * variable indexes its array with a value that is not a constant, and nothing loads or copies the
 * variable whole. No device needed. */
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fs_test.h"
#include "fs_trace_comp.h"
#include "fs_trace_ubo_comp.h"
#include "fs_trace_texel_comp.h"

enum {
    OP_CONSTANT_TRUE = 41,
    OP_CONSTANT_FALSE = 42,
    OP_CONSTANT = 43,
    OP_CONSTANT_COMPOSITE = 44,
    OP_CONSTANT_NULL = 46,
    OP_SPEC_CONSTANT_TRUE = 48,
    OP_SPEC_CONSTANT_FALSE = 49,
    OP_SPEC_CONSTANT = 50,
    OP_SPEC_CONSTANT_COMPOSITE = 51,
    OP_SPEC_CONSTANT_OP = 52,
    OP_VARIABLE = 59,
    OP_LOAD = 61,
    OP_COPY_MEMORY = 63,
    OP_ACCESS_CHAIN = 65,
    OP_IN_BOUNDS_ACCESS_CHAIN = 66,
    OP_PTR_ACCESS_CHAIN = 67,
    OP_DECORATE = 71,
    OP_COPY_OBJECT = 83,
    DEC_BINDING = 33,
    DEC_DESCRIPTOR_SET = 34,
    SC_UNIFORM = 2
};

typedef struct spv_info {
    uint32_t bound;
    uint8_t *is_const;   /* per id: a constant or specialization constant (folded before NIR passes) */
    int32_t *binding;    /* per id: Binding decoration, -1 none */
    int32_t *set;        /* per id: DescriptorSet decoration, -1 none */
    uint8_t *is_uniform; /* per id: an OpVariable in the Uniform storage class */
} spv_info;

static bool spv_scan(const uint32_t *w, size_t n, spv_info *s)
{
    memset(s, 0, sizeof *s);
    if (n < 5 || w[0] != 0x07230203u) return false;
    s->bound = w[3];
    s->is_const = calloc(s->bound, 1);
    s->is_uniform = calloc(s->bound, 1);
    s->binding = malloc(s->bound * sizeof *s->binding);
    s->set = malloc(s->bound * sizeof *s->set);
    if (!s->is_const || !s->is_uniform || !s->binding || !s->set) return false;
    for (uint32_t i = 0; i < s->bound; i++) s->binding[i] = s->set[i] = -1;
    for (size_t i = 5; i < n;) {
        uint32_t op = w[i] & 0xffffu, len = w[i] >> 16;
        if (len == 0 || i + len > n) return false;
        const uint32_t *a = &w[i + 1];
        switch (op) {
        case OP_CONSTANT_TRUE:
        case OP_CONSTANT_FALSE:
        case OP_CONSTANT:
        case OP_CONSTANT_COMPOSITE:
        case OP_CONSTANT_NULL:
        case OP_SPEC_CONSTANT_TRUE:
        case OP_SPEC_CONSTANT_FALSE:
        case OP_SPEC_CONSTANT:
        case OP_SPEC_CONSTANT_COMPOSITE:
        case OP_SPEC_CONSTANT_OP:
            if (len >= 3 && a[1] < s->bound) s->is_const[a[1]] = 1;
            break;
        case OP_VARIABLE:
            if (len >= 4 && a[1] < s->bound && a[2] == SC_UNIFORM) s->is_uniform[a[1]] = 1;
            break;
        case OP_DECORATE:
            if (len >= 4 && a[0] < s->bound && a[1] == DEC_BINDING) s->binding[a[0]] = (int32_t)a[2];
            if (len >= 4 && a[0] < s->bound && a[1] == DEC_DESCRIPTOR_SET) s->set[a[0]] = (int32_t)a[2];
            break;
        default:
            break;
        }
        i += len;
    }
    return true;
}

static void spv_free(spv_info *s)
{
    free(s->is_const);
    free(s->is_uniform);
    free(s->binding);
    free(s->set);
}

/* Checks one build; returns the number of access chains from P it saw (all with a run-time index). */
static int check_build(const char *name, const uint32_t *w, size_t n)
{
    spv_info s;
    bool ok = spv_scan(w, n, &s);
    CHECK(ok);
    if (!ok) {
        spv_free(&s);
        return 0;
    }
    uint32_t params = 0;
    for (uint32_t id = 1; id < s.bound; id++)
        if (s.is_uniform[id] && s.binding[id] == 0 && (s.set[id] == 0 || s.set[id] == -1)) params = id;
    if (!params) fprintf(stderr, "%s: no uniform variable at binding 0\n", name);
    CHECK(params != 0);
    int chains = 0, bad = 0;
    for (size_t i = 5; params && i < n;) {
        uint32_t op = w[i] & 0xffffu, len = w[i] >> 16;
        const uint32_t *a = &w[i + 1];
        if ((op == OP_ACCESS_CHAIN || op == OP_IN_BOUNDS_ACCESS_CHAIN || op == OP_PTR_ACCESS_CHAIN) && len >= 4 && a[2] == params) {
            /* base, then index 0: the block's member (the array P_slot), index 1: the element */
            chains++;
            bool dynamic = len >= 6 && a[4] < s.bound && !s.is_const[a[4]];
            if (op == OP_PTR_ACCESS_CHAIN) dynamic = false; /* an element operand first: not the form trace.comp uses */
            if (!dynamic) {
                if (bad < 5) fprintf(stderr, "%s: access chain %u into the params block at word %zu has a constant element index\n", name, a[1], i);
                bad++;
            }
        }
        if ((op == OP_LOAD && len >= 4 && a[2] == params) || (op == OP_COPY_OBJECT && len >= 4 && a[2] == params) ||
            (op == OP_COPY_MEMORY && len >= 3 && (a[0] == params || a[1] == params))) {
            if (bad < 5) fprintf(stderr, "%s: the params block is loaded or copied whole at word %zu\n", name, i);
            bad++;
        }
        i += len;
    }
    CHECK_EQ_INT(bad, 0);
    printf("%s: %d access chains into the frame parameters, %d with a constant index\n", name, chains, bad);
    spv_free(&s);
    return chains;
}

int main(void)
{
    /* the generic and specialized pipelines of each scene access come from these three modules */
    CHECK(check_build("trace (storage)", fs_trace_comp, sizeof fs_trace_comp / 4) > 10);
    CHECK(check_build("trace (uniform buffers)", fs_trace_ubo_comp, sizeof fs_trace_ubo_comp / 4) > 10);
    CHECK(check_build("trace (texel buffers)", fs_trace_texel_comp, sizeof fs_trace_texel_comp / 4) > 10);
    return TEST_RESULT();
}
