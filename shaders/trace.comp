// trace.comp - the GPU tracer: one invocation per pixel, rays carried in each polytope's local
// coordinates (docs/math.md "the gluing map"), one straight step per polytope (paper Section 4):
// nearest object vs exit facet, through a door patch into the glued polytope by its affine
// isometry, stop on a wall or object. Shading (docs/shading.md, docs/lighting.md): Phong with shadow
// rays walked back along the light-ray paths (Sec. 4.2, Fig. 7), Whitted ray tracing (mirror and
// Fresnel refraction, an explicit stack instead of recursion) and Lambertian path tracing with
// next-event estimation through the same paths, accumulated over several dispatches.
#version 460
#extension GL_GOOGLE_include_directive : require
#extension GL_KHR_shader_subgroup_basic : require
#extension GL_KHR_shader_subgroup_ballot : require
#extension GL_KHR_shader_subgroup_arithmetic : require
#extension GL_EXT_control_flow_attributes : require
#include "fs_gpu_types.h"

layout(local_size_x = FS_GPU_LOCAL_X, local_size_y = FS_GPU_LOCAL_Y) in;

// Scene data, read through NAME_at(i). lavapipe (Mesa 22.3) loads a storage buffer element with a
// divergent index one lane at a time (a loop with branches per dword); a uniform buffer with one
// scalar gather per dword; a uniform texel buffer (RGBA32UI) with one 16-byte gather per vec4. So
// there are three variants of this file (shaders/CMakeLists.txt): FS_SCENE_TEXEL (default: no size
// limit, fastest on lavapipe), FS_SCENE_UBO (each array <= 64 KiB) and plain storage buffers (the
// generic form, kept as a cross-check). The accessors come from the struct field lists; every
// binding is declared here from the one list FS_GPU_TRACE_BINDINGS (fs_gpu_types.h), by its kind.
#if defined(FS_SCENE_TEXEL)
#define FS_DECL_SCENE(B, T, name) FS_DECL_TEXEL(B, T, name)
#elif defined(FS_SCENE_UBO)
#define FS_DECL_SCENE(B, T, name) layout(std140, binding = B) uniform name##_buf { T name[FS_GPU_UBO_CAP(T)]; }; \
    T name##_at(uint i) { return name[i]; }
#else
#define FS_DECL_SCENE(B, T, name) FS_DECL_STORAGE(B, T, name)
#endif
#define FS_DECL_TEXEL(B, T, name) layout(binding = B) uniform usamplerBuffer name##_tb; \
    T name##_at(uint i) { return fs_gpu_fetch_##T(name##_tb, i); }
#define FS_DECL_STORAGE(B, T, name) layout(std430, binding = B) readonly buffer name##_buf { T name[]; }; \
    T name##_at(uint i) { return name[i]; }
// The frame parameters are an array of one, read at an index the compiler cannot fold (P below).
#define FS_DECL_PARAMS(B, T, name) layout(std140, binding = B) uniform name##_buf { T name##_slot[1]; };
#define FS_DECL_OUT(B, T, name) layout(std430, binding = B) writeonly buffer name##_buf { T name[]; };
#define FS_DECL_ACCUM(B, T, name) layout(std430, binding = B) buffer name##_buf { T name[]; };
#define FS_DECL_FRAME(B, T, name) layout(std430, binding = B) readonly buffer name##_buf { T name[]; };
#define FS_DECL(NAME, B, KIND, T, name) FS_DECL_##KIND(B, T, name)
FS_GPU_TRACE_BINDINGS(FS_DECL)
// P, the frame parameters, read at a run-time index that is always 0 (the dispatch is 2-D, so
// gl_WorkGroupID.z = 0): no load of P has a constant offset. lavapipe (Mesa 22.3) "inlines" a uniform
// buffer value into the shader when an if or loop condition depends on a constant-offset load of it,
// and then rebuilds the shader at every dispatch; a bug there bakes in the word at offset 0
// (cam_pos.x) instead of the condition's values, so every frame whose camera moved was a full LLVM
// compile of the trace pass (~0.3-0.8 s; docs/streaming.md "Shader rebuilds on lavapipe").
#define P P_slot[gl_WorkGroupID.z]

const float INF = 1.0 / 0.0;   // +infinity

// What the scene contains (FS_GPU_FEAT_*), a specialization constant set per scene: llvmpipe runs
// both sides of every branch and every loop body at least once under a mask, so code for features
// the scene lacks (meshes, door patches, non-box rooms, ...) would cost time on every step. The
// default (all bits) is the generic shader.
layout(constant_id = 0) const uint FS_FEATURES = 0xffffffffu;
#define HAS(f) ((FS_FEATURES & (f)) != 0u)
// Self-glued box rooms with translation doors (walk's fast path), and with them few plain shadow
// primitives per room held in registers (self_prims_load). The generic shader (all bits) has neither.
#define SELF_SHIFT ((FS_FEATURES & FS_GPU_FEAT_DOOR_MOVES) == 0u)
#define SELF_PRIMS (SELF_SHIFT && HAS(FS_GPU_FEAT_OBJECTS) && \
                    (FS_FEATURES & (FS_GPU_FEAT_MANY_PRIMS | FS_GPU_FEAT_PRIM_MESH | FS_GPU_FEAT_PRIM_SLOW | FS_GPU_FEAT_BVH_TOP)) == 0u)
// The render mode compiled in (bits 24..26; FS_GPU_MODE_ANY in the generic shader: read P.mode at run time).
const uint SPEC_MODE = (FS_FEATURES >> FS_GPU_FEAT_MODE_SHIFT) & 7u;
// The scene has cut faces (FS_GPU_FEAT_CUT): shadow rays take the cut walk and have no first window.
// A specialized shader has it as a feature bit; the generic one (every bit) reads it per scene from
// P.scene_flags, so that an uncut scene keeps its first-window cull there too.
bool cut_world()
{
    return HAS(FS_GPU_FEAT_CUT) && (FS_FEATURES != FS_GPU_FEAT_ALL || (P.scene_flags & FS_GPU_SCENE_CUT) != 0u);
}

// Slab test. inv = 1 / d with zero components replaced by a huge value (no NaN from 0 * inf).
float hit_aabb(vec3 o, vec3 inv, vec3 bmin, vec3 bmax)
{
    vec3 t0 = (bmin - o) * inv, t1 = (bmax - o) * inv;
    vec3 lo = min(t0, t1), hi = max(t0, t1);
    float tn = max(max(lo.x, lo.y), lo.z), tf = min(min(hi.x, hi.y), hi.z);
    if (tf < tn || tf <= FS_GPU_T_MIN) return INF;
    return tn > FS_GPU_T_MIN ? tn : tf;
}

float hit_sphere(vec3 o, vec3 d, vec4 s)
{
    vec3 oc = o - s.xyz;
    float b = dot(oc, d), c = dot(oc, oc) - s.w * s.w;
    float h = b * b - c;
    if (h < 0.0) return INF;
    h = sqrt(h);
    float t = -b - h;
    if (t > FS_GPU_T_MIN) return t;
    t = -b + h;
    return t > FS_GPU_T_MIN ? t : INF;
}

// Moller-Trumbore (hit_tri_at: the triangle's v0, e1, e2 given, e.g. from a shadow primitive).
float hit_tri_at(vec3 o, vec3 d, vec3 v0, vec3 e1, vec3 e2)
{
    vec3 p = cross(d, e2);
    float det = dot(e1, p);
    if (abs(det) < 1e-12) return INF;
    float inv_det = 1.0 / det;
    vec3 s = o - v0;
    float u = dot(s, p) * inv_det;
    if (u < 0.0 || u > 1.0) return INF;
    vec3 q = cross(s, e1);
    float v = dot(d, q) * inv_det;
    if (v < 0.0 || u + v > 1.0) return INF;
    float t = dot(e2, q) * inv_det;
    return t > FS_GPU_T_MIN ? t : INF;
}
float hit_tri(vec3 o, vec3 d, uint i)
{
    fs_gpu_tri tr = tris_at(i);
    return hit_tri_at(o, d, tr.v0.xyz, tr.e1.xyz, tr.e2.xyz);
}

// A dielectric object hit at p along d (N faces the ray): the Fresnel-Schlick reflectance, and in
// refr the refracted direction (the zero vector at total internal reflection, where F = 1). The ray
// is inside the object when it leaves it: a sphere when it moves away from the centre, a box or a
// mesh when the point just behind p is strictly within the bounds. Whitted and path tracing alike.
float fresnel(fs_gpu_object ob, vec3 p, vec3 d, vec3 N, float ior, out vec3 refr)
{
    bool inside = (HAS(FS_GPU_FEAT_SPHERE) && ob.kind == FS_GPU_OBJ_SPHERE) ? dot(p - ob.a.xyz, d) > 0.0
                : (all(greaterThan(p - d * 1e-4, ob.a.xyz)) && all(lessThan(p - d * 1e-4, ob.b.xyz)));
    float eta = inside ? ior : 1.0 / ior;
    float cosi = clamp(dot(-d, N), 0.0, 1.0);
    refr = refract(d, N, eta);
    float r0 = (1.0 - ior) / (1.0 + ior); r0 *= r0;
    float cosx = inside ? sqrt(max(1.0 - eta * eta * (1.0 - cosi * cosi), 0.0)) : cosi;   // Schlick on the outer side
    return dot(refr, refr) == 0.0 ? 1.0 : r0 + (1.0 - r0) * pow(1.0 - cosx, 5.0);
}

vec3 safe_inverse(vec3 d)
{
    return 1.0 / mix(d, vec3(1e-30), equal(d, vec3(0.0)));
}

// ---- BVH traversal (docs/rendering.md "Acceleration"; the C twin is engine/gpu/fs_gpu_bvh.c) ----
// Entry t of a node's box within [0, tmax], INF when missed.
float hit_node(fs_gpu_bvh_node n, vec3 o, vec3 inv, float tmax)
{
    vec3 t0 = (n.lo.xyz - o) * inv, t1 = (n.hi.xyz - o) * inv;
    vec3 a = min(t0, t1), b = max(t0, t1);
    float tn = max(max(a.x, a.y), max(a.z, 0.0)), tf = min(min(b.x, b.y), min(b.z, tmax));
    return tn <= tf ? tn : INF;
}

// Nearest stored triangle of the mesh placed by instance ins hit with t < tmax (any: the first
// found), by its bottom-level BVH; the caller has tested the object's bounds. Two loops in turn
// ("while-while"): the node loop opens internal nodes (both children of one node, adjacent, one
// 64-byte read, box-tested together; of the hit internal children the nearer is next, the farther
// goes on a stack with its entry t, dropped when a nearer hit was found since) until the lane has a
// hit leaf child waiting (or nothing is left); then the triangle loop tests the waiting leaves, the
// nearer first. Costs on llvmpipe (8 lanes; every branch and every loop body runs, masked;
// docs/rendering.md "Acceleration"): a ray opens ~20 nodes but tests only 1-2 leaves, so the
// triangle code, which an if-if loop ran (masked) in every node iteration, now runs once per leaf
// round; a node is named by its children's index (an internal child's lo.w), so the parent's read is
// the only one; the top 4 stack entries live in named registers (a dynamically indexed array is
// scratch memory, one store per lane), deeper ones spill to an array. tri gets the stored triangle.
#define FS_BVH_PUSH(n, t) { if (sp >= 4) { stack[sp - 4] = s3; stack_t[sp - 4] = q3; } \
    s3 = s2; q3 = q2; s2 = s1; q2 = q1; s1 = s0; q1 = q0; s0 = n; q0 = t; sp++; }
#define FS_BVH_POP() { s0 = s1; q0 = q1; s1 = s2; q1 = q2; s2 = s3; q2 = q3; sp--; \
    if (sp >= 4) { s3 = stack[sp - 4]; q3 = stack_t[sp - 4]; } }
float hit_mesh(fs_gpu_instance ins, vec3 o, vec3 d, float tmax, bool any, inout uint tri)
{
    if (ins.identity == 0u) {   // into the mesh's own coordinates (the same t along the ray)
        o = vec3(dot(ins.row0.xyz, o) + ins.row0.w, dot(ins.row1.xyz, o) + ins.row1.w, dot(ins.row2.xyz, o) + ins.row2.w);
        d = vec3(dot(ins.row0.xyz, d), dot(ins.row1.xyz, d), dot(ins.row2.xyz, d));
    }
    vec3 inv = safe_inverse(d);
    uint stack[FS_GPU_BVH_STACK];   // entries 4.. (0..3: s0..s3, s0 the top)
    float stack_t[FS_GPU_BVH_STACK];
    uint s0 = 0u, s1 = 0u, s2 = 0u, s3 = 0u;
    float q0 = INF, q1 = INF, q2 = INF, q3 = INF;
    int sp = 0;
    float best = tmax;
    bool found = false;
    fs_gpu_bvh_node root = bvh_nodes_at(ins.root);
    // node: the next internal node to open, named by its children's index (0: none; an internal
    // node's children never start at 0, node 0 being a polytope's top-level root), node_t its entry t.
    // f0, c0 (the nearer) and f1, c1: the hit leaf children waiting for their triangles.
    uint node = 0u, f0 = 0u, c0 = 0u, f1 = 0u, c1 = 0u;
    float node_t = 0.0;
    if (root.hi.w != 0.0) { f0 = uint(root.lo.w); c0 = uint(root.hi.w); } else node = uint(root.lo.w);
    for (;;) {
        // 1. open internal nodes, the nearer child first, until a hit leaf turns up or none is left
        while (c0 == 0u) {
            if (node == 0u) {
                while (sp > 0) {   // pop until an entry still nearer than the best hit
                    node = s0;
                    node_t = q0;
                    FS_BVH_POP()
                    if (node_t < best) break;
                    node = 0u;
                }
                if (node == 0u) break;
            }
            fs_gpu_bvh_node L = bvh_nodes_at(node), R = bvh_nodes_at(node + 1u);
            float tl = hit_node(L, o, inv, best), tr = hit_node(R, o, inv, best);
            uint lw = uint(L.lo.w), rw = uint(R.lo.w), in0 = 0u, in1 = 0u;
            if (tl != INF) { if (L.hi.w != 0.0) { f0 = lw; c0 = uint(L.hi.w); } else in0 = lw; }
            if (tr != INF) {
                if (R.hi.w == 0.0) in1 = rw;
                else if (c0 == 0u) { f0 = rw; c0 = uint(R.hi.w); }
                else if (tr < tl) { f1 = f0; c1 = c0; f0 = rw; c0 = uint(R.hi.w); }
                else { f1 = rw; c1 = uint(R.hi.w); }
            }
            bool lnear = in1 == 0u || (in0 != 0u && tl <= tr);
            node = lnear ? in0 : in1;
            node_t = lnear ? tl : tr;
            if (in0 != 0u && in1 != 0u && sp < FS_GPU_BVH_STACK + 4) FS_BVH_PUSH(lnear ? in1 : in0, lnear ? tr : tl)
        }
        if (c0 == 0u) break;
        // 2. the waiting leaves' triangles, the nearer leaf first
        uint n = c0 + c1;
        for (uint k = 0u; k < n; k++) {
            uint ti = ins.first_tri + (k < c0 ? f0 + k : f1 + (k - c0));
            float t = hit_tri(o, d, ti);
            if (t < best) { best = t; tri = ti; found = true; }
        }
        c0 = 0u; c1 = 0u;
        if (any && found) break;
        if (node != 0u && !(node_t < best)) node = 0u;
    }
    return found ? best : INF;
}
#undef FS_BVH_PUSH
#undef FS_BVH_POP

// Nearest hit of mesh object i (bounds bmin, bmax, ntris stored triangles) with t < tmax (INF if
// none; any: stop at its first triangle); tri gets the triangle hit (stored index).
float hit_mesh_object(uint i, vec3 bmin, vec3 bmax, uint ntris, vec3 o, vec3 d, vec3 inv, float tmax, bool any, out uint tri)
{
    tri = 0u;
    if (hit_aabb(o, inv, bmin, bmax) == INF) return INF;
    if (HAS(FS_GPU_FEAT_MESH_BVH)) return hit_mesh(instances_at(i), o, d, tmax, any, tri);
    // Only small meshes in the scene: every stored triangle of the instance, in the mesh's coordinates.
    fs_gpu_instance ins = instances_at(i);
    if (ins.identity == 0u) {
        o = vec3(dot(ins.row0.xyz, o) + ins.row0.w, dot(ins.row1.xyz, o) + ins.row1.w, dot(ins.row2.xyz, o) + ins.row2.w);
        d = vec3(dot(ins.row0.xyz, d), dot(ins.row1.xyz, d), dot(ins.row2.xyz, d));
    }
    float best = tmax;
    bool found = false;
    for (uint k = 0u; k < ntris; k++) {
        float t = hit_tri(o, d, ins.first_tri + k);
        if (t < best) { best = t; tri = ins.first_tri + k; found = true; }
    }
    return found ? best : INF;
}

// Nearest hit of object i with t < tmax (INF if none; any: a mesh stops at its first triangle);
// tri gets the mesh triangle hit (stored index).
float hit_object(uint i, vec3 o, vec3 d, vec3 inv, float tmax, bool any, out uint tri)
{
    fs_gpu_object ob = objects_at(i);
    tri = 0u;
    if (!HAS(FS_GPU_FEAT_SPHERE | FS_GPU_FEAT_MESH)) return hit_aabb(o, inv, ob.a.xyz, ob.b.xyz);
    if (HAS(FS_GPU_FEAT_BOX_OBJ) && ob.kind == FS_GPU_OBJ_BOX) return hit_aabb(o, inv, ob.a.xyz, ob.b.xyz);
    if (HAS(FS_GPU_FEAT_SPHERE) && ob.kind == FS_GPU_OBJ_SPHERE) return hit_sphere(o, d, ob.a);
    if (!HAS(FS_GPU_FEAT_MESH)) return INF;
    return hit_mesh_object(i, ob.a.xyz, ob.b.xyz, ob.ntris, o, d, inv, tmax, any, tri);
}

// Nearest object of polytope poly (= pt) hit with t < tmax, by the polytope's top-level BVH (root:
// node poly, leaves of one object each); any: stop at the first (shadow rays). obj gets the object,
// tri the stored mesh triangle.
float hit_objects(uint poly, fs_gpu_polytope pt, vec3 o, vec3 d, vec3 inv, float tmax, bool any, out uint obj, out uint tri)
{
    obj = 0u; tri = 0u;
    if (pt.nobjects == 0u) return INF;
    uint stack[FS_GPU_BVH_STACK];
    float stack_t[FS_GPU_BVH_STACK];
    int sp = 0;
    float best = tmax;
    bool found = false;
    uint node = poly;
    if (hit_node(bvh_nodes_at(node), o, inv, best) == INF) return INF;
    for (;;) {
        fs_gpu_bvh_node n = bvh_nodes_at(node);
        uint first = uint(n.lo.w), cnt = uint(n.hi.w);
        bool pop = true;
        if (cnt > 0u) {
            uint ti;
            float t = hit_object(first, o, d, inv, best, any, ti);
            if (t < best) { best = t; obj = first; tri = ti; found = true; }
            if (any && found) break;
        } else {
            float tl = hit_node(bvh_nodes_at(first), o, inv, best), tr = hit_node(bvh_nodes_at(first + 1u), o, inv, best);
            if (tl != INF || tr != INF) {
                pop = false;
                bool lnear = tl <= tr;
                node = lnear ? first : first + 1u;
                if (tl != INF && tr != INF && sp < FS_GPU_BVH_STACK) {
                    stack[sp] = lnear ? first + 1u : first;
                    stack_t[sp] = lnear ? tr : tl;
                    sp++;
                }
            }
        }
        if (pop) {
            while (sp > 0 && stack_t[sp - 1] >= best) sp--;
            if (sp == 0) break;
            sp--;
            node = stack[sp];
        }
    }
    return found ? best : INF;
}

// Unit normal of stored mesh triangle tri of object obj in the polytope's coordinates: an
// instance's normal goes back by the transpose of its map (rows: polytope -> mesh coordinates).
vec3 mesh_normal(uint obj, uint tri)
{
    fs_gpu_tri tr = tris_at(tri);
    vec3 n = cross(tr.e1.xyz, tr.e2.xyz);
    fs_gpu_instance ins = instances_at(obj);
    if (ins.identity == 0u) n = n.x * ins.row0.xyz + n.y * ins.row1.xyz + n.z * ins.row2.xyz;
    return normalize(n);
}

bool in_patch(fs_gpu_door dr, vec3 x)
{
    uint k = 0u;
    if (dr.nedges != 0u) do {
        vec4 e = edges_at(dr.first_edge + k).plane;
        if (dot(e.xyz, x) > e.w + FS_GPU_PATCH_TOL) return false;
        k++;
    } while (k < dr.nedges);
    return true;
}

// Nearest dynamic sphere of polytope poly (INF if none); k gets its index.
float hit_dynamic(uint poly, vec3 o, vec3 d, out uint k)
{
    float best = INF;
    k = 0u;
    for (uint i = 0u; HAS(FS_GPU_FEAT_DYNAMIC) && i < P.ndyn_spheres; i++) {
        if (dyn_spheres[i].polytope != poly) continue;
        float t = hit_sphere(o, d, dyn_spheres[i].sphere);
        if (t < best) { best = t; k = i; }
    }
    return best;
}

// SELF_PRIMS: the shadow primitives of the one room a ray (and every shadow ray of its
// pixel) stays in, held in registers: the walk's object test and occluded() read them at constant
// indices (unrolled loops) instead of gathering them from the scene on every step and segment.
// Loaded by walk(), which every shading of a pixel follows in the same room.
vec4 sp_a[FS_GPU_SELF_PRIMS_MAX], sp_b[FS_GPU_SELF_PRIMS_MAX];
uint sp_n;
fs_gpu_polytope sp_pt;   // SELF_SHIFT: the room of the pixel's rays (set by walk), for the shadow rays
void self_prims_load(fs_gpu_polytope pt)
{
    sp_n = uint(prims_at(pt.first_prim).a.x);
    [[unroll]] for (uint k = 0u; k < FS_GPU_SELF_PRIMS_MAX; k++) {
        fs_gpu_prim q = prims_at(k < sp_n ? pt.first_prim + 1u + k : pt.first_prim);
        sp_a[k] = q.a;
        sp_b[k] = q.b;
    }
}

// Any object (or dynamic sphere) of polytope poly (= pt) between so and so + len * sd.
bool occluded(uint poly, fs_gpu_polytope pt, vec3 so, vec3 sd, float len)
{
    uint kd_;
    if (HAS(FS_GPU_FEAT_DYNAMIC) && hit_dynamic(poly, so, sd, kd_) < len) return true;
    if (!HAS(FS_GPU_FEAT_OBJECTS)) return false;
    vec3 inv = safe_inverse(sd);
    uint obj, tri;
    if (HAS(FS_GPU_FEAT_BVH_TOP)) {
        return hit_objects(poly, pt, so, sd, inv, len, true, obj, tri) < len;
    }
    // A few objects (no FS_GPU_FEAT_BVH_TOP): the polytope's shadow primitives (fs_gpu_types.h
    // fs_gpu_prim) in one loop, cheaper on lavapipe than a tree walk or a loop over the objects
    // (docs/rendering.md "Shadow rays on lavapipe"). Each entry runs the tests of every kind the
    // scene has (llvmpipe would run them under a mask anyway) and keeps its own kind's; a triangle
    // counts only when the last gate (its mesh's bounds, hit_object's first test) was passed. Any
    // blocker ends the ray, so the order of the tests does not change the answer.
    if (SELF_PRIMS) {   // the room's primitives in registers (self_prims_load)
        bool hit = false;
        [[unroll]] for (uint k = 0u; k < FS_GPU_SELF_PRIMS_MAX; k++) {
            float kind = sp_b[k].w, t = INF;
            if (HAS(FS_GPU_FEAT_BOX_OBJ)) {
                float tb = hit_aabb(so, inv, sp_a[k].xyz, sp_b[k].xyz);
                if (kind == FS_GPU_PRIM_BOX) t = tb;
            }
            if (HAS(FS_GPU_FEAT_SPHERE) && kind == FS_GPU_PRIM_SPHERE) t = hit_sphere(so, sd, sp_a[k]);
            hit = hit || (k < sp_n && t < len);
        }
        return hit;
    }
    fs_gpu_prim h = prims_at(pt.first_prim);
    uint n = uint(h.a.x);
    // The block's bounds (the header's b, c: every box, mesh bounds and sphere, the spheres with a
    // margin): a segment whose ray misses them misses every simple entry, and its lane leaves the
    // loop below at once (on llvmpipe the loop then costs one masked pass, not n, when a chunk's
    // rays all miss). The slab test is hit_aabb's and monotone in the planes: exact for the boxes and
    // the mesh gates, which are tested as hit_aabb tests them.
    uint ns = n;   // the simple entries this lane tests (n still locates the slow entries)
    if (h.b.w != 0.0 && hit_aabb(so, inv, h.b.xyz, h.c.xyz) == INF) ns = 0u;
    bool gate = false;
    uint k = 1u;
    if (ns != 0u) do {
        fs_gpu_prim q = prims_at(pt.first_prim + k);
        float kind = q.b.w, t = INF;
        if (HAS(FS_GPU_FEAT_BOX_OBJ | FS_GPU_FEAT_PRIM_MESH)) {
            float tb = hit_aabb(so, inv, q.a.xyz, q.b.xyz);
            if (kind == FS_GPU_PRIM_BOX) t = tb;
            if (HAS(FS_GPU_FEAT_PRIM_MESH) && kind == FS_GPU_PRIM_GATE) gate = tb != INF;
        }
        if (HAS(FS_GPU_FEAT_SPHERE) && kind == FS_GPU_PRIM_SPHERE) t = hit_sphere(so, sd, q.a);
        if (HAS(FS_GPU_FEAT_PRIM_MESH) && kind == FS_GPU_PRIM_TRI && gate) t = hit_tri_at(so, sd, q.a.xyz, q.b.xyz, q.c.xyz);
        if (t < len) return true;
        k++;
    } while (k <= ns);
    // Meshes with a BVH or a non-identity instance map: as hit_object tests them, from the entry's
    // copy of the bounds (no read of the object).
    uint m = uint(h.a.y);
    k = 0u;
    if (HAS(FS_GPU_FEAT_PRIM_SLOW) && m != 0u) do {
        fs_gpu_prim q = prims_at(pt.first_prim + 1u + n + k);
        if (hit_mesh_object(pt.first_object + uint(q.a.w), q.a.xyz, q.b.xyz, uint(q.b.w), so, sd, inv, len, true, tri) < len)
            return true;
        k++;
    } while (k < m);
    return false;
}

// ---- skies of outdoor polytopes (fs_gpu_sky; the same lookup as fs_sky_radiance on the CPU) ----
// A ray that ended on wall `facet` (hit kind 1) of polytope poly left through an open side.
bool sky_open(uint hk, uint poly, uint facet)
{
    return HAS(FS_GPU_FEAT_SKY) && hk == 1u && skies_at(poly).width != 0u && ((skies_at(poly).open_mask >> facet) & 1u) != 0u;
}
vec3 sky_texel(fs_gpu_sky k, int i, int j)
{
    return sky_texels[k.first_texel + uint(j) * k.width + uint(i)].rgb;
}
// Radiance of poly's sky in local direction d: lat-long, u = 0.5 - (phi - rotation) / 2pi wrapped,
// v = 0.5 - theta / pi, bilinear between texel centres (wrap in u, clamp in v), times the intensity.
vec3 sky_radiance(uint poly, vec3 d)
{
    fs_gpu_sky k = skies_at(poly);
    vec2 r = vec2(k.frame.x * d.x + k.frame.y * d.y, k.frame.x * d.y - k.frame.y * d.x);   // turned by -rotation
    float len = length(d);
    if (!(len > 0.0)) return vec3(0.0);
    float phi = (r.x == 0.0 && r.y == 0.0) ? 0.0 : atan(r.y, r.x);
    float theta = asin(clamp(d.z / len, -1.0, 1.0));
    float u = 0.5 - phi * (1.0 / 6.28318530718), v = 0.5 - theta * (1.0 / 3.14159265359);
    u -= floor(u);
    int W = int(k.width), H = int(k.height);
    float x = u * float(W) - 0.5, y = v * float(H) - 0.5;
    float x0 = floor(x), y0 = floor(y);
    float fx = x - x0, fy = y - y0;
    int i0 = int(x0) % W;
    if (i0 < 0) i0 += W;
    int i1 = (i0 + 1) % W;
    int j0 = clamp(int(y0), 0, H - 1), j1 = clamp(int(y0) + 1, 0, H - 1);
    vec3 top = mix(sky_texel(k, i0, j0), sky_texel(k, i1, j0), fx);
    vec3 bot = mix(sky_texel(k, i0, j1), sky_texel(k, i1, j1), fx);
    return mix(top, bot, fy) * k.frame.z;
}

// Importance sampling of poly's sky (docs/shading.md "Sky light"; the C twins fs_gpu_sky_sample and
// fs_gpu_sky_pdf): the piecewise-constant density of the map's fs_gpu_sky_dist tables, a row by its
// marginal CDF, then a cell of it by the row's CDF, uniform within the cell. The solid-angle pdf is
// p(u, v) / (2 pi^2 sin theta), theta the angle from the zenith.
uint sky_search(uint e, uint n, float x)   // first j in [0, n) with CDF entry e + j above x (n - 1: none)
{
    uint lo = 0u, hi = n - 1u;
    while (lo < hi) {
        uint mid = (lo + hi) >> 1u;
        if (sky_dist_at(e + mid).c.x > x) hi = mid; else lo = mid + 1u;
    }
    return lo;
}
bool sky_sample(uint poly, vec2 xi, out vec3 d, out float pdf)
{
    fs_gpu_sky k = skies_at(poly);
    d = vec3(0.0, 0.0, 1.0); pdf = 0.0;
    uint W = k.width, H = k.height;
    uint j = sky_search(k.first_dist, H, xi.x);
    vec4 rj = sky_dist_at(k.first_dist + j).c;
    float c0 = j > 0u ? sky_dist_at(k.first_dist + j - 1u).c.x : 0.0;
    float fv = rj.y > 0.0 ? clamp((xi.x - c0) / rj.y, 0.0, 1.0) : 0.5;
    uint row = k.first_dist + H + j * W;
    uint i = sky_search(row, W, xi.y);
    vec4 ci = sky_dist_at(row + i).c;
    float a0 = i > 0u ? sky_dist_at(row + i - 1u).c.x : 0.0, pc = ci.x - a0;
    float fu = pc > 0.0 ? clamp((xi.y - a0) / pc, 0.0, 1.0) : 0.5;
    float u = (float(i) + fu) / float(W), v = (float(j) + fv) / float(H);
    float st = sin(3.14159265359 * v);
    if (!(st > 1e-6) || !(ci.y > 0.0)) return false;
    float phi = (0.5 - u) * 6.28318530718, el = (0.5 - v) * 3.14159265359;
    vec2 r = cos(el) * vec2(cos(phi), sin(phi));
    d = vec3(k.frame.x * r.x - k.frame.y * r.y, k.frame.y * r.x + k.frame.x * r.y, sin(el));   // turned by +rotation
    pdf = ci.y / (19.7392088022 * st);   // 2 pi^2
    return true;
}
float sky_pdf(uint poly, vec3 d)   // d unit
{
    fs_gpu_sky k = skies_at(poly);
    vec2 r = vec2(k.frame.x * d.x + k.frame.y * d.y, k.frame.x * d.y - k.frame.y * d.x);
    float st = length(r);
    if (!(st > 1e-6)) return 0.0;
    float u = 0.5 - atan(r.y, r.x) * (1.0 / 6.28318530718), v = 0.5 - asin(clamp(d.z, -1.0, 1.0)) * (1.0 / 3.14159265359);
    u -= floor(u);
    uint i = min(uint(u * float(k.width)), k.width - 1u), j = min(uint(max(v * float(k.height), 0.0)), k.height - 1u);
    return sky_dist_at(k.first_dist + k.height + j * k.width + i).c.y / (19.7392088022 * st);
}

// ---- textures (docs/shading.md "Textures"; the C twin is engine/world/fs_texture.c) ----
// Bilinear in level entry e: texel centres at ((i + 0.5) / W, (j + 0.5) / H); repeat takes the
// fractional part of uv, clamp clamps uv to [0, 1] (then the indices to the edge).
vec3 tex_bilinear(uint e, uint wrap, vec2 uv)
{
    fs_gpu_tex_level L = tex_levels_at(e);
    int W = int(L.width), H = int(L.height);
    if (wrap == FS_GPU_TEX_WRAP_REPEAT) uv -= floor(uv);
    else uv = clamp(uv, 0.0, 1.0);
    vec2 x = uv * vec2(float(W), float(H)) - 0.5;
    vec2 x0 = floor(x), f = x - x0;
    ivec2 i0 = ivec2(x0), i1 = i0 + 1;
    if (wrap == FS_GPU_TEX_WRAP_REPEAT) {
        // uv in [0, 1]: i0 >= -1, i1 <= W (no negative modulo, undefined in GLSL)
        i0 = ivec2(i0.x < 0 ? W - 1 : i0.x, i0.y < 0 ? H - 1 : i0.y);
        i1 = ivec2(i1.x >= W ? i1.x - W : i1.x, i1.y >= H ? i1.y - H : i1.y);
        i0 = min(i0, ivec2(W - 1, H - 1));
    } else {
        i0 = clamp(i0, ivec2(0), ivec2(W - 1, H - 1));
        i1 = clamp(i1, ivec2(0), ivec2(W - 1, H - 1));
    }
    uint b = L.first_texel;
    vec3 a00 = tex_texels_at(b + uint(i0.y * W + i0.x)).rgba.rgb, a10 = tex_texels_at(b + uint(i0.y * W + i1.x)).rgba.rgb;
    vec3 a01 = tex_texels_at(b + uint(i1.y * W + i0.x)).rgba.rgb, a11 = tex_texels_at(b + uint(i1.y * W + i1.x)).rgba.rgb;
    vec3 top = a00 + (a10 - a00) * f.x, bot = a01 + (a11 - a01) * f.x;
    return top + (bot - top) * f.y;
}

// The texel colour (linear RGB) of texture entry k (material optics.z - 1) at the hit p of a wall
// (hit_kind 1, facet hit_index) or a mesh (2, object hit_index, stored triangle hit_tri), seen along
// d with N facing the ray after a path of length dist: trilinear at level log2(ray-cone width x
// texels per unit length / |N.d|), the cone widening by 2 tan(fov / 2) / height per unit length.
vec3 tex_color(uint k, uint poly, uint hit_kind, uint hit_index, uint hit_tri, vec3 p, vec3 d, vec3 N, float dist)
{
    vec2 uv = vec2(0.0);
    float dens = 0.0;
    if (hit_kind == 1u) {
        fs_gpu_facet_uv fu = facet_uvs_at(polytopes_at(poly).first_facet + hit_index);
        vec3 r = p - fu.origin.xyz;
        uv = vec2(dot(r, fu.a.xyz), dot(r, fu.b.xyz));
        dens = fu.origin.w;
    } else if (HAS(FS_GPU_FEAT_MESH) && hit_kind == 2u) {
        fs_gpu_instance ins = instances_at(hit_index);
        vec3 q = p;
        float s2 = 1.0;
        if (ins.identity == 0u) {
            q = vec3(dot(ins.row0.xyz, p) + ins.row0.w, dot(ins.row1.xyz, p) + ins.row1.w, dot(ins.row2.xyz, p) + ins.row2.w);
            s2 = dot(ins.row0.xyz, ins.row0.xyz);
        }
        fs_gpu_tri tr = tris_at(hit_tri);
        vec3 e1 = tr.e1.xyz, e2 = tr.e2.xyz, r = q - tr.v0.xyz;
        float d00 = dot(e1, e1), d01 = dot(e1, e2), d11 = dot(e2, e2), d20 = dot(r, e1), d21 = dot(r, e2);
        float den = d00 * d11 - d01 * d01;
        float b1 = den != 0.0 ? (d11 * d20 - d01 * d21) / den : 0.0, b2 = den != 0.0 ? (d00 * d21 - d01 * d20) / den : 0.0;
        fs_gpu_tri_uv tu = tri_uvs_at(hit_tri);
        uv = tu.uv01.xy + b1 * (tu.uv01.zw - tu.uv01.xy) + b2 * (tu.uv2.xy - tu.uv01.xy);
        dens = tu.uv2.z * s2;
    }
    fs_gpu_tex_level L0 = tex_levels_at(k);
    uint levels = L0.info & 0xffu, wrap = L0.info >> 8;
    float spread = 2.0 * P.cam_view.w / float(P.height);
    float foot = dist * spread * sqrt(float(L0.width) * float(L0.height) * dens) / max(abs(dot(N, d)), 1e-4);
    float lev = foot > 0.0 ? clamp(log2(foot), 0.0, float(levels - 1u)) : 0.0;
    uint l0 = uint(floor(lev)), l1 = min(l0 + 1u, levels - 1u);
    vec3 c0 = tex_bilinear(k + l0, wrap, uv), c1 = tex_bilinear(k + l1, wrap, uv);
    return c0 + (c1 - c0) * (lev - float(l0));
}

uint checker2(float a, float b, float s)
{
    return uint(int(floor(a / s)) + int(floor(b / s))) & 1u;
}

// Exit of the ray (o, d) from polytope pt: the nearest facet plane it leaves through, skipping the
// entry facet (box rooms: by slabs, the entry plane is never ahead). Returns t (INF: none), facet.
float exit_facet(fs_gpu_polytope pt, vec3 o, vec3 d, vec3 inv, uint skip, out uint facet)
{
    float t_exit = INF;
    facet = 0u;
    if (HAS(FS_GPU_FEAT_BOX_ROOM) && (!HAS(FS_GPU_FEAT_GENERAL_ROOM) || pt.box_size.w != 0.0)) {   // FS_GPU_POLY_BOX
        // Box [0,size]: the exit plane on each axis is size where d > 0, 0 where d < 0.
        // (No dynamic vector indexing here: llvmpipe spills it to scratch memory.)
        bvec3 pos = greaterThan(d, vec3(0.0));
        // (a cut piece is a box off the origin, [box_lo, box_size]: only scenes with cut faces read it)
        vec3 tt = (mix(HAS(FS_GPU_FEAT_CUT) ? pt.box_lo.xyz : vec3(0.0), pt.box_size.xyz, pos) - o) * inv;
        tt = mix(tt, vec3(INF), equal(d, vec3(0.0)));
        uvec3 fid = uvec3(0u, 2u, 4u) + uvec3(pos);
        if (tt.x <= tt.y && tt.x <= tt.z) { t_exit = tt.x; facet = fid.x; }
        else if (tt.y <= tt.z) { t_exit = tt.y; facet = fid.y; }
        else { t_exit = tt.z; facet = fid.z; }
    } else {
        for (uint k = 0u; k < pt.nfacets; k++) {
            vec4 pl = facets_at(pt.first_facet + k).plane;
            float dn = dot(pl.xyz, d);
            if (dn > 0.0 && k != skip) {
                float t = (pl.w - dot(pl.xyz, o)) / dn;
                if (t < t_exit) { t_exit = t; facet = k; }
            }
        }
    }
    return max(t_exit, 0.0);   // a point a rounding error outside leaves at once
}

vec3 door_point(fs_gpu_door dr, vec3 x)
{
    return vec3(dot(dr.row0.xyz, x) + dr.row0.w, dot(dr.row1.xyz, x) + dr.row1.w, dot(dr.row2.xyz, x) + dr.row2.w);
}
vec3 door_dir(fs_gpu_door dr, vec3 d)
{
    return vec3(dot(dr.row0.xyz, d), dot(dr.row1.xyz, d), dot(dr.row2.xyz, d));
}

// ---- a ray through the polytopes (docs/shading.md "Walking") ----
// State (o, d, poly, skip) and the budget used so far (dist, crossings) are updated in place; the ray
// ends on hit_kind 0 (background: budget or nothing), 1 (wall: facet hit_index), 2 (object
// hit_index, mesh triangle hit_tri) or 3 (dynamic sphere hit_index) at o + hit_t d.
void walk(inout vec3 o, inout vec3 d, inout uint poly, inout uint skip, inout float dist, inout uint crossings,
          inout uint steps, out uint hit_kind, out uint hit_index, out uint hit_tri, out float hit_t)
{
    float max_dist = P.cam_up.w;
    hit_kind = 0u; hit_index = 0u; hit_tri = 0u; hit_t = 0.0;
    // After a door, an object face lying in the door plane is at t = 0, which the hit tests' t > T_MIN
    // would skip (the box rendered hollow): objects are tested from a point backed off behind the
    // door plane, where nothing of this polytope lies. 1e-4 is well above float rounding of o.
    float back = 0.0;
    uint max_crossings = P.max_crossings;
    // A world of self-glued box rooms whose doors are pure translations (no FS_GPU_FEAT_DOOR_MOVES, e.g.
    // the 3-torus): the ray never leaves its room and the signs of d never change, so it can only exit
    // through one facet per axis, the same on every step. The room and those three facets' doors are
    // read once here instead of on every step (on lavapipe each read is a gather per lane); every
    // step then computes exactly what the generic step computes, from the same values.
    fs_gpu_polytope pt0;
    uvec3 sh_fid = uvec3(0u, 2u, 4u) + uvec3(greaterThan(d, vec3(0.0)));
    bvec3 sh_has = bvec3(false);
    uvec3 sh_to_facet = uvec3(0u);
    vec4 sh_x0 = vec4(0.0), sh_x1 = vec4(0.0), sh_x2 = vec4(0.0), sh_y0 = vec4(0.0), sh_y1 = vec4(0.0), sh_y2 = vec4(0.0);
    vec4 sh_z0 = vec4(0.0), sh_z1 = vec4(0.0), sh_z2 = vec4(0.0);
    if (SELF_SHIFT) {
        pt0 = polytopes_at(poly);
        sp_pt = pt0;
        if (SELF_PRIMS) self_prims_load(pt0);
        fs_gpu_facet fx = facets_at(pt0.first_facet + sh_fid.x), fy = facets_at(pt0.first_facet + sh_fid.y),
                     fz = facets_at(pt0.first_facet + sh_fid.z);
        sh_has = bvec3(fx.ndoors > 0u, fy.ndoors > 0u, fz.ndoors > 0u);
        fs_gpu_door dx = doors_at(sh_has.x ? fx.first_door : 0u), dy = doors_at(sh_has.y ? fy.first_door : 0u),
                    dz = doors_at(sh_has.z ? fz.first_door : 0u);
        sh_x0 = dx.row0; sh_x1 = dx.row1; sh_x2 = dx.row2;
        sh_y0 = dy.row0; sh_y1 = dy.row1; sh_y2 = dy.row2;
        sh_z0 = dz.row0; sh_z1 = dz.row1; sh_z2 = dz.row2;
        sh_to_facet = uvec3(dx.to_facet, dy.to_facet, dz.to_facet);
    }
    for (;;) {
        steps++;
        fs_gpu_polytope pt = SELF_SHIFT ? pt0 : polytopes_at(poly);
        vec3 inv = safe_inverse(d);

        float t_obj = INF;
        uint obj = 0u, obj_tri = 0u;
        vec3 ob_o = o - back * d;
        if (HAS(FS_GPU_FEAT_OBJECTS) && HAS(FS_GPU_FEAT_BVH_TOP)) {
            t_obj = hit_objects(poly, pt, ob_o, d, inv, INF, false, obj, obj_tri) - back;
        } else if (HAS(FS_GPU_FEAT_OBJECTS) && SELF_PRIMS) {
            // The loop below on the primitives held in registers (boxes and spheres only): the same
            // tests, in the same order, with the same comparisons.
            [[unroll]] for (uint k = 0u; k < FS_GPU_SELF_PRIMS_MAX; k++) {
                float kind = sp_b[k].w, t = INF;
                uint local = uint(kind == FS_GPU_PRIM_SPHERE ? sp_b[k].x : sp_a[k].w);
                if (HAS(FS_GPU_FEAT_BOX_OBJ)) {
                    float tb = hit_aabb(ob_o, inv, sp_a[k].xyz, sp_b[k].xyz);
                    if (kind == FS_GPU_PRIM_BOX) t = tb;
                }
                if (HAS(FS_GPU_FEAT_SPHERE) && kind == FS_GPU_PRIM_SPHERE) t = hit_sphere(ob_o, d, sp_a[k]);
                t -= back;
                if (k < sp_n && t < t_obj) { t_obj = t; obj = pt.first_object + local; obj_tri = 0u; }
            }
        } else if (HAS(FS_GPU_FEAT_OBJECTS) && !HAS(FS_GPU_FEAT_PRIM_SLOW)) {
            // The shadow primitives (fs_gpu_prim) in one loop, in object order, each object's
            // test and comparison exactly as the loop below makes them (the same t, the same ties:
            // the first object wins): a mesh's triangles get hit_object's tmax (t_obj + back at its
            // gate) and its best hit is compared after its last triangle.
            fs_gpu_prim h = prims_at(pt.first_prim);
            uint n = uint(h.a.x), mobj = 0u, mtri = 0u;
            bool gate = false, mfound = false;
            float mbest = INF;
            for (uint k = 1u; k <= n; k++) {
                fs_gpu_prim q = prims_at(pt.first_prim + k);
                float kind = q.b.w, t = INF;
                uint local = uint(kind == FS_GPU_PRIM_SPHERE ? q.b.x : q.a.w);
                if (HAS(FS_GPU_FEAT_BOX_OBJ | FS_GPU_FEAT_PRIM_MESH)) {
                    float tb = hit_aabb(ob_o, inv, q.a.xyz, q.b.xyz);
                    if (kind == FS_GPU_PRIM_BOX) t = tb;
                    if (HAS(FS_GPU_FEAT_PRIM_MESH) && kind == FS_GPU_PRIM_GATE) {
                        gate = tb != INF; mbest = t_obj + back; mfound = false; mobj = local;
                    }
                }
                if (HAS(FS_GPU_FEAT_SPHERE) && kind == FS_GPU_PRIM_SPHERE) t = hit_sphere(ob_o, d, q.a);
                if (kind != FS_GPU_PRIM_TRI) {
                    t -= back;
                    if (t < t_obj) { t_obj = t; obj = pt.first_object + local; obj_tri = 0u; }
                } else if (HAS(FS_GPU_FEAT_PRIM_MESH)) {
                    float tt = gate ? hit_tri_at(ob_o, d, q.a.xyz, q.b.xyz, q.c.xyz) : INF;
                    if (tt < mbest) { mbest = tt; mtri = uint(q.a.w); mfound = true; }
                    if (q.c.w != 0.0 && mfound && mbest - back < t_obj) {   // the mesh's last triangle
                        t_obj = mbest - back; obj = pt.first_object + mobj; obj_tri = mtri;
                    }
                }
            }
            // a triangle's local index -> the stored one (hit_object's tri)
            if (HAS(FS_GPU_FEAT_PRIM_MESH) && t_obj != INF) {
                fs_gpu_object ob = objects_at(obj);
                if (ob.kind == FS_GPU_OBJ_MESH) obj_tri += ob.first_tri;
            }
        } else {
            // A few objects (no FS_GPU_FEAT_BVH_TOP): one by one, cheaper on lavapipe than a tree walk.
            for (uint k = 0u; HAS(FS_GPU_FEAT_OBJECTS) && k < pt.nobjects; k++) {
                uint tri;
                float t = hit_object(pt.first_object + k, ob_o, d, inv, t_obj + back, false, tri) - back;
                if (t < t_obj) { t_obj = t; obj = pt.first_object + k; obj_tri = tri; }
            }
        }
        uint obj_kind = 2u;
        if (HAS(FS_GPU_FEAT_DYNAMIC)) {
            uint kdyn;
            float t = hit_dynamic(poly, o, d, kdyn);
            if (t < t_obj) { t_obj = t; obj = kdyn; obj_kind = 3u; }
        }
        uint facet;
        float t_exit = exit_facet(pt, o, d, inv, skip, facet);

        if (t_obj < t_exit) {
            if (dist + t_obj <= max_dist) { hit_kind = obj_kind; hit_index = obj; hit_tri = obj_tri; hit_t = t_obj; }
            return;
        }
        if (t_exit == INF || dist + t_exit > max_dist) return;

        vec3 x = o + t_exit * d;
        if (SELF_SHIFT) {
            // facet is sh_fid's component of its axis (the slab exit above, with the same signs of d)
            bool ax = facet == sh_fid.x, ay = facet == sh_fid.y;
            if (!(ax ? sh_has.x : ay ? sh_has.y : sh_has.z)) { hit_kind = 1u; hit_index = facet; hit_t = t_exit; return; }
            if (crossings + 1u > max_crossings) return;
            if (HAS(FS_GPU_FEAT_RESIDENCY) && resident[poly] == 0u) return;
            crossings++;
            dist += t_exit;
            fs_gpu_door dr;
            dr.row0 = ax ? sh_x0 : ay ? sh_y0 : sh_z0;
            dr.row1 = ax ? sh_x1 : ay ? sh_y1 : sh_z1;
            dr.row2 = ax ? sh_x2 : ay ? sh_y2 : sh_z2;
            o = door_point(dr, x);
            d = normalize(door_dir(dr, d));
            skip = ax ? sh_to_facet.x : ay ? sh_to_facet.y : sh_to_facet.z;
            back = 1e-4;
            continue;
        }
        fs_gpu_facet fc = facets_at(pt.first_facet + facet);
        uint door = 0xffffffffu;
        if (!HAS(FS_GPU_FEAT_PATCH | FS_GPU_FEAT_MULTIDOOR)) {
            if (fc.ndoors > 0u) door = fc.first_door;   // every door is one whole facet: no search
        } else {
            for (uint k = 0u; k < fc.ndoors; k++)
                if (in_patch(doors_at(fc.first_door + k), x)) { door = fc.first_door + k; break; }
        }
        if (door == 0xffffffffu) { hit_kind = 1u; hit_index = facet; hit_t = t_exit; return; }
        fs_gpu_door dr = doors_at(door);
        // A cut face (fs_gpu_door.cut) joins two pieces of one designed room: not a crossing.
        bool cut = HAS(FS_GPU_FEAT_CUT) && dr.cut != 0u;
        if (!cut && crossings + 1u > max_crossings) return;

        // Streaming: a ray entering a polytope that is not resident ends as background.
        if (HAS(FS_GPU_FEAT_RESIDENCY) && resident[dr.to] == 0u) return;
        if (!cut) crossings++;
        dist += t_exit;
        o = door_point(dr, x);
        d = normalize(door_dir(dr, d));
        poly = dr.to;
        skip = dr.to_facet;
        back = 1e-4;
    }
}

// ---- random numbers (path tracing, fast light): PCG hash per pixel, sample and seed ----
uint rng_state;
uint pcg(uint v)
{
    uint s = v * 747796405u + 2891336453u;
    uint w = ((s >> ((s >> 28u) + 4u)) ^ s) * 277803737u;
    return (w >> 22u) ^ w;
}
float rnd()
{
    rng_state = pcg(rng_state);
    return float(rng_state >> 8) * (1.0 / 16777216.0);
}

// ---- the shadow ray of one light-ray path (docs/lighting.md "The shadow ray", Fig. 7c-7f) ----
// From so (already offset along the normal) towards the unfolded light at distance len in
// direction L, walked back through the path's doors one polytope at a time: blocked by any object,
// invalid when it leaves through a door not on the path or a wall (Fig. 7d, 7e) or the light lies
// before the next door.
// t0 >= 0: the caller has passed path_first_window, which found the first exit at t0 (the same
// exit test on the same ray, so the first step skips it); t0 < 0: not tested yet.
bool shadow_lit_cut(uint poly, vec3 so, vec3 L, float len, fs_gpu_path pa);
bool shadow_lit(uint poly, vec3 so, vec3 L, float len, fs_gpu_path pa, float t0)
{
    if (cut_world()) return shadow_lit_cut(poly, so, L, len, pa);
    vec3 x = so, dir = L;
    float left = len;
    uint c = poly, skip = 0xffffffffu;
    uint j = 0u;
    if (pa.door_count != 0u) do {
        fs_gpu_walk_door wd = walk_doors_at(pa.first_door + j);
        fs_gpu_polytope pt = SELF_SHIFT ? sp_pt : polytopes_at(c);   // c never changes there
        float t;
        if (j == 0u && t0 >= 0.0) {
            t = t0;
        } else {
            vec3 inv = safe_inverse(dir);
            uint facet;
            t = exit_facet(pt, x, dir, inv, skip, facet);
            if (t == INF) return false;
            // The wrong exit (Fig. 7d, 7e) is tested before the objects: the same answer (either way
            // not lit), but a path that cannot reach the point costs no object tests.
            if (left <= t || facet != wd.facet) return false;
        }
        vec3 xe = x + t * dir;
        fs_gpu_door dr = doors_at(wd.door);
        if (!(j == 0u && t0 >= 0.0) && HAS(FS_GPU_FEAT_PATCH) && !in_patch(dr, xe)) return false;
        if (occluded(c, pt, x, dir, min(t, left))) return false;
        x = door_point(dr, xe);
        dir = normalize(door_dir(dr, dir));
        left -= t;
        c = dr.to;
        skip = dr.to_facet;
        j++;
    } while (j < pa.door_count);
    return !occluded(c, SELF_SHIFT ? sp_pt : polytopes_at(c), x, dir, left);
}

// The shadow ray in a world with cut faces (docs/lighting.md "Cut faces"): a cut face on the way is
// crossed without taking one of the path's doors, and the path's door is matched by its group (any
// part of the designed door), so one path serves every piece of the room; otherwise as shadow_lit.
// A straight segment crosses each cut plane of a convex room at most once: the steps are bounded.
bool shadow_lit_cut(uint poly, vec3 so, vec3 L, float len, fs_gpu_path pa)
{
    vec3 x = so, dir = L;
    float left = len;
    uint c = poly, skip = 0xffffffffu, j = 0u;
    for (uint step = 0u; step < (pa.door_count + 1u) * 32u; step++) {
        fs_gpu_polytope pt = polytopes_at(c);
        vec3 inv = safe_inverse(dir);
        uint facet;
        float t = exit_facet(pt, x, dir, inv, skip, facet);
        bool last = j == pa.door_count; // in the light's room
        if (last && (t == INF || left <= t)) return !occluded(c, pt, x, dir, left);
        if (t == INF) return false;
        if (!last && left <= t) return false;
        vec3 xe = x + t * dir;
        fs_gpu_facet fc = facets_at(pt.first_facet + facet);
        uint door = 0xffffffffu;
        for (uint k = 0u; k < fc.ndoors; k++)
            if (in_patch(doors_at(fc.first_door + k), xe)) { door = fc.first_door + k; break; }
        if (door == 0xffffffffu) return false;
        fs_gpu_door dr = doors_at(door);
        if (dr.cut == 0u) {
            if (last || dr.group != doors_at(walk_doors_at(pa.first_door + j).door).group) return false;
            j++;
        }
        if (occluded(c, pt, x, dir, min(t, left))) return false;
        x = door_point(dr, xe);
        dir = normalize(door_dir(dr, dir));
        left -= t;
        c = dr.to;
        skip = dr.to_facet;
    }
    return false;
}

// Phong terms of one path's light at so (unshadowed): colour x attenuation x (kd N.L + ks spec).
// Lu, dl: unit direction and distance to the unfolded light. Zero when the surface faces away or the
// light is beyond the budget.
// L: the path's light (lights_at(pa.light)), which the callers keep across paths of one light.
vec3 path_phong(fs_gpu_path pa, fs_gpu_light L, vec3 so, vec3 N, vec3 V, vec3 kd, vec3 ks, float shininess, out vec3 Lu,
                out float dl)
{
    vec3 Ld = pa.light_pos.xyz - so;
    dl = length(Ld);
    Lu = Ld / dl;
    float ndl = dot(N, Lu);
    if (!(ndl > 0.0) || dl > P.cam_up.w) return vec3(0.0);
    float att = L.color.w / (1.0 + L.pos.w * dl * dl);
    vec3 R = 2.0 * ndl * N - Lu;
    float rv = max(dot(R, V), 0.0);
    float spec = rv > 0.0 ? pow(rv, shininess) : (shininess == 0.0 ? 1.0 : 0.0);
    return L.color.rgb * att * (kd * ndl + ks * spec);
}

// The first window of a path seen from so (the cheap culling test, docs/lighting.md "Many paths"):
// the segment towards the unfolded light must leave poly (= pt) through the facet of the path's
// first walk door, inside that door's patch, before reaching the light. A path of length 0 (the
// light's own polytope) always passes. Necessary for the shadow ray to be lit, so culling by it
// changes no lit path.
// t0: the exit distance (0 for a path of length 0), which shadow_lit can take for its first step.
bool path_first_window(fs_gpu_polytope pt, vec3 so, vec3 Lu, float dl, fs_gpu_path pa, out float t0)
{
    t0 = 0.0;
    if (pa.door_count == 0u) return true;
    // With cut faces the first exit may be a cut face, or another piece's part of the door: no cull
    // here; the path's cone, which then covers its first door too, culls instead (cone_from).
    if (cut_world()) { t0 = -1.0; return true; }
    fs_gpu_walk_door wd = walk_doors_at(pa.first_door);
    uint facet;
    float t = exit_facet(pt, so, Lu, safe_inverse(Lu), 0xffffffffu, facet);
    t0 = t;
    if (t == INF || dl <= t || facet != wd.facet) return false;
    return !HAS(FS_GPU_FEAT_PATCH) || in_patch(doors_at(wd.door), so + t * Lu);
}

// The cone of path slot `path` (an index into paths) seen from so at distance dl from its unfolded
// light (docs/lighting.md "Culling by the window"): so can be lit by the path only if the segment to
// the light crosses the path's window, i.e. so lies inside every plane of the cone, here up to the
// angle ang. The exact sum takes ang = FS_GPU_CONE_TOL, wider than what the float32 shadow ray lets
// through, so culling by it removes no lit path; the fast mode takes 0 (the window's own boundary:
// on the lattice the cell edges, where the beams are, are window edges, and a band around them
// would let in paths whose segment passes the wrong door, only to be found unlit). A path without a
// cone (planes 0) always passes.
// The shortest path whose cone is tested: 2 doors (the first window has covered the cone over one
// door's whole patch), or 1 in a world with cut faces (no first window there; the cone of a path of
// one door is that door's whole designed patch seen from the light).
uint cone_from()
{
    return cut_world() ? 1u : 2u;
}
bool path_cone_in(uint path, vec3 so, float dl, float ang)
{
    // Read plane by plane (the planes are packed first, longest window edge first, zeros after): a
    // lane stops at its first failed plane, and the loop ends when the chunk's lanes all have.
    int base = int(path) * FS_GPU_CONE_PLANES;
    float tol = -ang * dl;
    int j = 0;
    do {
        vec4 pl = uintBitsToFloat(texelFetch(path_cones_tb, base + j));
        if (pl == vec4(0.0)) break;
        if (dot(pl.xyz, so) + pl.w < tol) return false;
        j++;
    } while (j < FS_GPU_CONE_PLANES);
    return true;
}

// The fast mode's culling of path slot k of range r at so (facing, budget, the first window, and for
// a path of two doors or more the cone at the window's exact boundary), then its unshadowed
// Phong term u (path_phong's) and weight w = u.r + u.g + u.b; false: culled (u, w not set). The
// specular power comes after the culling, so a culled path costs no pow.
bool path_fast_term(fs_gpu_path_range r, uint k, fs_gpu_polytope pt, vec3 so, vec3 N, vec3 V, vec3 kd, vec3 ks,
                    float shininess, inout fs_gpu_light L, inout uint lcur, out fs_gpu_path pa, out vec3 u, out float w)
{
    pa = paths_at(r.first + k);
    vec3 Ld = pa.light_pos.xyz - so;
    float dl = length(Ld);
    vec3 Lu = Ld / dl;
    float ndl = dot(N, Lu);
    float t0;
    if (!(ndl > 0.0) || dl > P.cam_up.w || !path_first_window(pt, so, Lu, dl, pa, t0) ||
        (pa.door_count >= cone_from() && !path_cone_in(r.first + k, so, dl, 0.0)))
        return false;
    if (pa.light != lcur) { L = lights_at(pa.light); lcur = pa.light; }
    float att = L.color.w / (1.0 + L.pos.w * dl * dl);
    vec3 R = 2.0 * ndl * N - Lu;
    float rv = max(dot(R, V), 0.0);
    float spec = rv > 0.0 ? pow(rv, shininess) : (shininess == 0.0 ? 1.0 : 0.0);
    u = L.color.rgb * att * (kd * ndl + ks * spec);
    w = u.r + u.g + u.b;
    return w > 0.0;
}

// Sum over the light-ray paths of polytope poly that reach p (Fig. 7f: each valid path on its own):
// Phong diffuse + specular (ks = 0 for the path tracer's next-event estimate). mask: bit i = path
// slot i of poly's range was lit (i < 4).
vec3 direct_light_exact(fs_gpu_path_range r, uint poly, vec3 so, vec3 N, vec3 V, vec3 kd, vec3 ks, float shininess, out uint mask)
{
    mask = 0u;
    vec3 c = vec3(0.0);
    // Phong and Whitted sum the slots [light_first, light_first + light_count) in this dispatch
    // (fs_gpu_params; light_count 0: all): the host splits a long sum over dispatches on lavapipe.
    bool ranged = P.light_count != 0u && (SPEC_MODE == FS_GPU_MODE_ANY ? P.mode : SPEC_MODE) != FS_GPU_MODE_PATH;
    uint k0 = ranged ? P.light_first : 0u;
    uint k1 = ranged ? min(r.count, k0 + min(P.light_count, r.count)) : r.count;
    fs_gpu_polytope pt = polytopes_at(poly);
    fs_gpu_light L;
    uint lcur = 0xffffffffu;
    // Three passes over each block of up to 32 slots (docs/shading.md "The exact light sum on
    // lavapipe"): llvmpipe runs every branch and every loop body under a mask (a loop as long as its
    // busiest lane), and a loop tested at the top runs its body once more, masked, after its last
    // trip; so the loops here are do-while loops, and each pass is one flat loop.
    // Pass 1 culls every slot (facing, within the budget, path_first_window, the cone): a bit mask of
    // the candidates. Pass 2 walks their shadow rays one segment per iteration (a segment: through
    // one polytope, to the next door of the path or to the light), so a lane whose ray ended goes on
    // with its next candidate while the others walk, and the object tests (occluded: the BVH of a
    // large mesh included) are one copy in one loop: a mask of the lit slots. Pass 3 adds their
    // Phong terms in slot order. Every test is the one shadow_lit makes (the same arithmetic on the
    // same values), so the same paths are lit and the sum is the same.
    uint b0 = k0;
    if (k0 < k1) do {
        uint b1 = min(b0 + 32u, k1), cand = 0u;
        uint k = b0;
        do {   // pass 1
            fs_gpu_path pa = paths_at(r.first + k);
            vec3 Ld = pa.light_pos.xyz - so;
            float dl = length(Ld);
            vec3 Lu = Ld / dl;
            float ndl = dot(N, Lu), t0;
            if (!(ndl > 0.0) || dl > P.cam_up.w || !path_first_window(pt, so, Lu, dl, pa, t0) ||
                (pa.door_count >= cone_from() && !path_cone_in(r.first + k, so, dl, FS_GPU_CONE_TOL))) {
                k++;
                continue;
            }
            cand |= 1u << (k - b0);
            k++;
        } while (k < b1);
        uint lit = 0u;
        if (cut_world()) {
            // cut faces: shadow_lit_cut per candidate (its own walk)
            if (cand != 0u) do {
                uint kc = b0 + uint(findLSB(cand));
                cand &= cand - 1u;
                fs_gpu_path pa = paths_at(r.first + kc);
                vec3 Ld = pa.light_pos.xyz - so;
                float dl = length(Ld);
                if (shadow_lit(poly, so, Ld / dl, dl, pa, -1.0)) lit |= 1u << (kc - b0);
            } while (cand != 0u);
        } else if (cand != 0u) {   // pass 2
            uint kc = b0 + uint(findLSB(cand));
            cand &= cand - 1u;
            fs_gpu_path pa = paths_at(r.first + kc);
            vec3 Ld = pa.light_pos.xyz - so;
            float left = length(Ld);
            vec3 x = so, dir = Ld / left;
            uint cp = poly, skip = 0xffffffffu, j = 0u;
            for (;;) {
                // segment j of candidate kc in polytope cp: as shadow_lit's step j (j = door_count:
                // its last test, towards the light); its first exit is path_first_window's (passed)
                fs_gpu_polytope pc = polytopes_at(cp);
                bool last = j == pa.door_count, ok = true;
                float t = left;
                vec3 xe = x;
                fs_gpu_door dr;
                if (!last) {
                    fs_gpu_walk_door wd = walk_doors_at(pa.first_door + j);
                    uint facet;
                    t = exit_facet(pc, x, dir, safe_inverse(dir), skip, facet);
                    if (t == INF || left <= t || facet != wd.facet) ok = false;
                    xe = x + t * dir;
                    dr = doors_at(wd.door);
                    if (ok && HAS(FS_GPU_FEAT_PATCH) && !in_patch(dr, xe)) ok = false;
                }
                if (ok && occluded(cp, pc, x, dir, last ? left : min(t, left))) ok = false;
                if (ok && !last) {
                    x = door_point(dr, xe);
                    dir = normalize(door_dir(dr, dir));
                    left -= t;
                    cp = dr.to;
                    skip = dr.to_facet;
                    j++;
                    continue;
                }
                if (ok) lit |= 1u << (kc - b0);
                if (cand == 0u) break;
                kc = b0 + uint(findLSB(cand));
                cand &= cand - 1u;
                pa = paths_at(r.first + kc);
                Ld = pa.light_pos.xyz - so;
                left = length(Ld);
                x = so; dir = Ld / left;
                cp = poly; skip = 0xffffffffu; j = 0u;
            }
        }
        if (lit != 0u) do {   // pass 3
            k = b0 + uint(findLSB(lit));
            lit &= lit - 1u;
            // the same arithmetic as pass 1, so the same Lu, dl and ndl
            fs_gpu_path pa = paths_at(r.first + k);
            vec3 Ld = pa.light_pos.xyz - so;
            float dl = length(Ld);
            vec3 Lu = Ld / dl;
            float ndl = dot(N, Lu);
            if (k < FS_GPU_MAX_LIGHT_MASK) mask |= 1u << k;
            // Paths are grouped by light: a lane reloads the light only when it changes (a per-lane
            // scene read is a gather on llvmpipe, and most worlds have a light or two).
            if (pa.light != lcur) { L = lights_at(pa.light); lcur = pa.light; }
            float att = L.color.w / (1.0 + L.pos.w * dl * dl);
            vec3 R = 2.0 * ndl * N - Lu;
            float rv = max(dot(R, V), 0.0);
            float spec = rv > 0.0 ? pow(rv, shininess) : (shininess == 0.0 ? 1.0 : 0.0);
            c += L.color.rgb * att * (kd * ndl + ks * spec);
        } while (lit != 0u);
        b0 += 32u;
    } while (b0 < k1);
    return c;
}

// Many paths (FS_GPU_LIGHT_FAST, more than FS_GPU_LIGHT_EXACT_MAX paths in poly; docs/lighting.md
// "Many paths"). Pass 1 computes each path's unshadowed Phong term u_k (zero when culled by
// path_first_window) and its weight w_k = u_k.r + u_k.g + u_k.b, and keeps the FS_GPU_LIGHT_HEAD
// largest (the head); the rest (the tail, total weight W) gets FS_GPU_LIGHT_TAIL picks by
// systematic resampling: pick s lands on the tail path whose stretch of the cumulative weight holds
// W (s + o) / TAIL, found by pass 2 (which stops at the last pick). Then one shadow ray per head
// path (added exactly) and per picked tail path, in a loop of their own (lockstep across lanes, see
// below); the tail adds (sum of the tail's u) x rho, rho = lit picks / picks. With o uniform in [0, 1) that is unbiased for white light (the path tracer's estimate,
// averaged over its samples). Phong and Whitted give the invocations of a subgroup (8 neighbouring
// pixels on lavapipe) the offsets o = (lane + xi) / size, one stratum each, and pool (lit, picks)
// over those that shade the same surface of the same polytope with the same normal: the tail's
// visibility is taken as constant over the tile (a tail shadow edge is blurred over it) and its
// picks form one stratified sample of the tail. Exact where at most HEAD paths pass the culling.
// The head is kept in named registers, not an array: llvmpipe puts a dynamically indexed local
// array in scratch memory. rng_state must be seeded per pixel.
// The head's weight among slots below x (an empty head entry weighs 0).
#define FS_HEAD_BELOW(x) ((i0 < (x) ? h0 : 0.0) + (i1 < (x) ? h1 : 0.0) + (i2 < (x) ? h2 : 0.0) + (i3 < (x) ? h3 : 0.0) + \
                          (i4 < (x) ? h4 : 0.0) + (i5 < (x) ? h5 : 0.0) + (i6 < (x) ? h6 : 0.0) + (i7 < (x) ? h7 : 0.0))
#define FS_LIGHT_BLOCKS 32
#define FS_HEAD_UP(a, b) if (h##b > h##a) { float tw = h##a; uint ti = i##a; h##a = h##b; i##a = i##b; h##b = tw; i##b = ti; }
vec3 direct_light_fast(fs_gpu_path_range r, uint poly, uint key, vec3 so, vec3 N, vec3 V, vec3 kd, vec3 ks, float shininess,
                       out uint mask)
{
    mask = 0u;
    fs_gpu_polytope pt = polytopes_at(poly);
    fs_gpu_light L;   // the light of the last path read (paths are grouped by light)
    uint lcur = 0xffffffffu;
    // head weights, h0 >= h1 >= ... >= h7 (0: empty), and their path slots
    float h0 = 0.0, h1 = 0.0, h2 = 0.0, h3 = 0.0, h4 = 0.0, h5 = 0.0, h6 = 0.0, h7 = 0.0;
    uint i0 = 0u, i1 = 0u, i2 = 0u, i3 = 0u, i4 = 0u, i5 = 0u, i6 = 0u, i7 = 0u;
    float wall = 0.0;
    vec3 uall = vec3(0.0);
    uint npass = 0u;   // paths that pass the culling
    // Checkpoints for pass 2: cps[b] is the passing weight of slots [0, b bs), so that pass 2 can
    // skip the blocks of bs slots that hold no pick (a handful of scratch words per pixel, against
    // a second evaluation of every path).
    float cps[FS_LIGHT_BLOCKS];
    uint bs = max(16u, (r.count + uint(FS_LIGHT_BLOCKS) - 1u) / uint(FS_LIGHT_BLOCKS));
    uint nb = (r.count + bs - 1u) / bs;
    bool blocks = nb > 4u;   // with at most 4 blocks pass 2 would visit them all anyway
    for (uint k = 0u, kb = 0u; k < r.count; k++) {
        if (blocks && k == kb) { cps[k / bs] = wall; kb += bs; }
        fs_gpu_path pa;
        vec3 u;
        float w;
        if (!path_fast_term(r, k, pt, so, N, V, kd, ks, shininess, L, lcur, pa, u, w)) continue;
        uall += u;
        wall += w;
        npass++;
        if (w > h7) {
            h7 = w; i7 = k;
            FS_HEAD_UP(6, 7) FS_HEAD_UP(5, 6) FS_HEAD_UP(4, 5) FS_HEAD_UP(3, 4)
            FS_HEAD_UP(2, 3) FS_HEAD_UP(1, 2) FS_HEAD_UP(0, 1)
        }
    }
    float W = wall - (h0 + h1 + h2 + h3 + h4 + h5 + h6 + h7);   // the tail's weight
    bool pool = (SPEC_MODE == FS_GPU_MODE_ANY ? P.mode : SPEC_MODE) != FS_GPU_MODE_PATH;
    float o = pool ? (float(gl_SubgroupInvocationID) + rnd()) / float(gl_SubgroupSize) : rnd();
    uint heads = uint(h0 > 0.0) + uint(h1 > 0.0) + uint(h2 > 0.0) + uint(h3 > 0.0) + uint(h4 > 0.0) + uint(h5 > 0.0) +
                 uint(h6 > 0.0) + uint(h7 > 0.0);
    // Pass 2, only with a tail: the path slots q0..q3 of the tail picks (ascending, repeats allowed).
    // A tail of at most TAIL paths gets them all, each with its own shadow ray (exact_tail: then the
    // point is summed exactly with at most HEAD + TAIL rays).
    uint q0 = 0u, q1 = 0u, q2 = 0u, q3 = 0u, npicks = 0u;
    bool exact_tail = npass - heads <= uint(FS_GPU_LIGHT_TAIL);
    if (npass > heads) {
        float cum = 0.0, step = W / float(FS_GPU_LIGHT_TAIL), next = o * step;
        for (uint b = 0u; b < nb && npicks < uint(FS_GPU_LIGHT_TAIL); b++) {
            uint k0 = b * bs, k1 = min(k0 + bs, r.count);
            // The tail's weight before the block and at its end: the checkpoints less the head's paths.
            float start = blocks ? cps[b] - FS_HEAD_BELOW(k0) : 0.0;
            float end = blocks ? (b + 1u < nb ? cps[b + 1u] : wall) - FS_HEAD_BELOW(k1) : 0.0;
            if (blocks) {
                if (exact_tail ? !(end - start > 0.0) : end <= next) continue;   // no tail path / no pick here
                cum = start;
            }
            for (uint k = k0; k < k1 && npicks < uint(FS_GPU_LIGHT_TAIL); k++) {
                if ((k == i0 && h0 > 0.0) || (k == i1 && h1 > 0.0) || (k == i2 && h2 > 0.0) || (k == i3 && h3 > 0.0) ||
                    (k == i4 && h4 > 0.0) || (k == i5 && h5 > 0.0) || (k == i6 && h6 > 0.0) || (k == i7 && h7 > 0.0))
                    continue;   // a head path
                fs_gpu_path pa;
                vec3 u;
                float w;
                if (!path_fast_term(r, k, pt, so, N, V, kd, ks, shininess, L, lcur, pa, u, w)) continue;
                cum += w;
                if (exact_tail) {
                    if (npicks == 0u) q0 = k; else if (npicks == 1u) q1 = k; else if (npicks == 2u) q2 = k; else q3 = k;
                    npicks++;
                    continue;
                }
                while (next < cum && npicks < uint(FS_GPU_LIGHT_TAIL)) {
                    if (npicks == 0u) q0 = k; else if (npicks == 1u) q1 = k; else if (npicks == 2u) q2 = k; else q3 = k;
                    npicks++;
                    next += step;
                }
            }
        }
    }
    // The shadow rays, one slot per loop iteration: slots 0 .. heads-1 are the head, then the tail
    // picks. On a SIMD device (llvmpipe: 8 lanes) the lanes of a chunk cast their s-th rays together,
    // so a chunk costs at most HEAD + TAIL rays however the lanes' paths differ (a loop over the path
    // slots with the ray inside would cost every slot that any lane needs).
    vec3 c = vec3(0.0), uhead = vec3(0.0);
    float lit = 0.0, picks = exact_tail ? 0.0 : float(npicks), prev_lit = 0.0;
    uint prev_k = 0xffffffffu;
    for (uint s = 0u; s < heads + npicks; s++) {
        bool head = s < heads || exact_tail;
        uint t = s - heads, k;
        if (s < heads)
            k = s == 0u ? i0 : s == 1u ? i1 : s == 2u ? i2 : s == 3u ? i3 : s == 4u ? i4 : s == 5u ? i5 : s == 6u ? i6 : i7;
        else
            k = t == 0u ? q0 : t == 1u ? q1 : t == 2u ? q2 : q3;
        if (!head && k == prev_k) { lit += prev_lit; continue; }   // the same tail path picked again
        fs_gpu_path pa = paths_at(r.first + k);
        vec3 Lu; float dl;
        if (pa.light != lcur) { L = lights_at(pa.light); lcur = pa.light; }
        vec3 u = path_phong(pa, L, so, N, V, kd, ks, shininess, Lu, dl);
        bool sl = shadow_lit(poly, so, Lu, dl, pa, -1.0);
        if (head) {
            uhead += u;
            if (!sl) continue;
            c += u;
            if (k < FS_GPU_MAX_LIGHT_MASK) mask |= 1u << k;
        } else {
            prev_k = k;
            prev_lit = sl ? 1.0 : 0.0;
            lit += prev_lit;
        }
    }
    if (pool) {
        // Pool (lit, picks) over the subgroup's invocations with the same surface, polytope and
        // normal: one group per round, led by the first invocation not yet served.
        bool served = false;
        for (;;) {
            if (served) break;
            uint lkey = subgroupBroadcastFirst(key), lpoly = subgroupBroadcastFirst(poly);
            vec3 lN = subgroupBroadcastFirst(N);
            bool mine = key == lkey && poly == lpoly && dot(N, lN) > 0.999;
            float gl = subgroupAdd(mine ? lit : 0.0), gp = subgroupAdd(mine ? picks : 0.0);
            if (mine) { lit = gl; picks = gp; served = true; }
        }
    }
    if (!exact_tail && picks > 0.0) c += max(uall - uhead, vec3(0.0)) * (lit / picks);
    return c;
}

// ---- the light tree (FS_GPU_LIGHT_TREE; docs/lighting.md "The light tree") ----
// The bound of inner node j of range r at so (fs_light_tree_bound, the C twin): an upper bound of
// the summed weights w of its paths (path_fast_term's w = u.r + u.g + u.b), 0 where none can light
// so (outside the lit box, beyond the budget, the light box behind the surface). kd, ks: the
// material's channel sums.
float lnode_bound(fs_gpu_light_node n, vec3 so, vec3 N, float kd, float ks, bool imp)
{
    if (any(lessThan(so, n.rlo.xyz)) || any(greaterThan(so, n.rhi.xyz))) return 0.0;
    vec3 e = max(max(n.lo.xyz - so, so - n.hi.xyz), vec3(0.0));
    float d2 = dot(e, e), dmin = sqrt(d2);
    float mx = dot(N, 0.5 * (n.lo.xyz + n.hi.xyz) - so) + dot(abs(N), 0.5 * (n.hi.xyz - n.lo.xyz));
    if (dmin > P.cam_up.w || !(mx > 0.0)) return 0.0;
    float cosb = dmin > 0.0 ? min(1.0, mx / dmin) : 1.0;
    // imp: the sampling importance, the attenuation at the box's centre instead of its nearest point
    // (positive where the bound is; the bound itself, with dmin near 0 for every box around the
    // room, tells near copies from far ones poorly)
    vec3 cc = 0.5 * (n.lo.xyz + n.hi.xyz) - so;
    float dd = imp ? dot(cc, cc) : d2;
    return n.lo.w / (1.0 + n.hi.w * dd) * (kd * cosb + ks);
}
// The weight of child code c of range r: a path slot's exact w (0 when culled, path_fast_term), an
// inner node's bound.
float lchild_weight(fs_gpu_path_range r, uint c, fs_gpu_polytope pt, vec3 so, vec3 N, vec3 V, vec3 kd, vec3 ks,
                    float shininess, inout fs_gpu_light L, inout uint lcur, bool imp)
{
    if ((c & FS_GPU_LNODE_LEAF) != 0u) {
        fs_gpu_path pa;
        vec3 u;
        float w;
        return path_fast_term(r, c & ~FS_GPU_LNODE_LEAF, pt, so, N, V, kd, ks, shininess, L, lcur, pa, u, w) ? w : 0.0;
    }
    return lnode_bound(light_nodes_at(r.first + c), so, N, kd.r + kd.g + kd.b, ks.r + ks.g + ks.b, imp);
}
// The cut (lightcuts): starting from the root, the inner entry of the largest bound is replaced by
// its children (dropping those of weight 0) while the cut has room (FS_GPU_LIGHT_CUT entries) and
// for at most 2 CUT steps. Each entry then stands for one path: a leaf for itself (multiplier 1),
// an inner node for one of FS_GPU_LIGHT_RIS candidates drawn down its subtree (each child with
// probability proportional to its importance), kept by resampling on the exact weight, multiplier
// mean(r) / w (r = w / pdf): e = u x multiplier estimates the entry's unshadowed sum without bias.
// Then the shadow rays as in direct_light_fast, over the cut's entries instead of all paths: the
// FS_GPU_LIGHT_HEAD entries of largest e get their own ray (e V), the rest (the tail) gets
// FS_GPU_LIGHT_TAIL systematic picks by e, and adds (sum of the tail's e) x lit picks / picks,
// pooled over the subgroup in Phong and Whitted. Node visits: O(CUT x RIS x log count); shadow
// rays at most HEAD + TAIL, however many paths the polytope has. Exact where the cut resolves
// every path that can light the point into leaves and at most HEAD + TAIL of them remain.
// The cut is kept in small arrays (scratch on llvmpipe).
vec3 direct_light_tree(fs_gpu_path_range r, uint poly, uint key, vec3 so, vec3 N, vec3 V, vec3 kd, vec3 ks,
                       float shininess, out uint mask)
{
    mask = 0u;
    fs_gpu_polytope pt = polytopes_at(poly);
    fs_gpu_light L;
    uint lcur = 0xffffffffu;
    const int CUT = FS_GPU_LIGHT_CUT;
    uint cid[CUT];
    float cw[CUT], ce[CUT];
    int n = 0;
    float w0 = lchild_weight(r, 0u, pt, so, N, V, kd, ks, shininess, L, lcur, false);
    if (w0 > 0.0) { cid[0] = 0u; cw[0] = w0; n = 1; }
    for (int it = 0; it < 2 * CUT; it++) {
        int j = -1;
        float best = 0.0;
        for (int i = 0; i < n; i++)
            if ((cid[i] & FS_GPU_LNODE_LEAF) == 0u && cw[i] > best) { best = cw[i]; j = i; }
        if (j < 0) break;
        fs_gpu_light_node nd = light_nodes_at(r.first + cid[j]);
        uint c0 = floatBitsToUint(nd.rlo.w), c1 = floatBitsToUint(nd.rhi.w);
        float a = lchild_weight(r, c0, pt, so, N, V, kd, ks, shininess, L, lcur, false);
        float b = lchild_weight(r, c1, pt, so, N, V, kd, ks, shininess, L, lcur, false);
        if (a > 0.0 && b > 0.0) {
            if (n == CUT) break;
            cid[j] = c0; cw[j] = a; cid[n] = c1; cw[n] = b; n++;
        } else if (a > 0.0 || b > 0.0) {
            cid[j] = a > 0.0 ? c0 : c1; cw[j] = max(a, b);
        } else {
            n--; cid[j] = cid[n]; cw[j] = cw[n];
        }
    }
    // One path per entry: cid becomes its leaf code, cw its multiplier, ce its estimated weight.
    for (int i = 0; i < n; i++) {
        uint c0i = cid[i];
        if ((c0i & FS_GPU_LNODE_LEAF) != 0u) { ce[i] = cw[i]; cw[i] = 1.0; continue; }
        float rsum = 0.0, wk = 0.0;
        uint keep = 0xffffffffu;
        for (int m = 0; m < FS_GPU_LIGHT_RIS; m++) {
            uint c = c0i;
            float inv = 1.0, wl = 0.0;
            for (int depth = 0; depth < 40 && (c & FS_GPU_LNODE_LEAF) == 0u; depth++) {
                fs_gpu_light_node nd = light_nodes_at(r.first + c);
                uint c0 = floatBitsToUint(nd.rlo.w), c1 = floatBitsToUint(nd.rhi.w);
                float a = lchild_weight(r, c0, pt, so, N, V, kd, ks, shininess, L, lcur, true);
                float b = lchild_weight(r, c1, pt, so, N, V, kd, ks, shininess, L, lcur, true);
                float t = a + b;
                if (!(t > 0.0)) { c = 0xffffffffu; break; }
                if (rnd() * t < a) { c = c0; inv *= t / a; wl = a; } else { c = c1; inv *= t / b; wl = b; }
            }
            if (c == 0xffffffffu) continue;
            float rr = wl * inv;
            rsum += rr;
            if (rnd() * rsum < rr) { keep = c; wk = wl; }
        }
        cid[i] = keep;
        cw[i] = keep != 0xffffffffu ? rsum / (float(FS_GPU_LIGHT_RIS) * wk) : 0.0;
        ce[i] = keep != 0xffffffffu ? rsum / float(FS_GPU_LIGHT_RIS) : 0.0;
    }
    // The head: the HEAD entries of largest ce (a bit mask over the entries, CUT <= 32).
    uint hm = 0u;
    int heads = 0;
    for (int h = 0; h < FS_GPU_LIGHT_HEAD; h++) {
        int j = -1;
        float best = 0.0;
        for (int i = 0; i < n; i++)
            if (((hm >> uint(i)) & 1u) == 0u && ce[i] > best) { best = ce[i]; j = i; }
        if (j < 0) break;
        hm |= 1u << uint(j);
        heads++;
    }
    float W = 0.0;
    int ntail = 0;
    for (int i = 0; i < n; i++)
        if (((hm >> uint(i)) & 1u) == 0u && ce[i] > 0.0) { W += ce[i]; ntail++; }
    bool exact_tail = ntail <= FS_GPU_LIGHT_TAIL;
    bool pool = (SPEC_MODE == FS_GPU_MODE_ANY ? P.mode : SPEC_MODE) != FS_GPU_MODE_PATH;
    float o = pool ? (float(gl_SubgroupInvocationID) + rnd()) / float(gl_SubgroupSize) : rnd();
    // The tail picks (entry indices, ascending, repeats allowed), or the whole tail when it is short.
    int q0 = 0, q1 = 0, q2 = 0, q3 = 0, npicks = 0;
    {
        float cum = 0.0, step = W / float(FS_GPU_LIGHT_TAIL), next = o * step;
        for (int i = 0; i < n && npicks < FS_GPU_LIGHT_TAIL; i++) {
            if (((hm >> uint(i)) & 1u) != 0u || !(ce[i] > 0.0)) continue;
            cum += ce[i];
            while ((exact_tail || next < cum) && npicks < FS_GPU_LIGHT_TAIL) {
                if (npicks == 0) q0 = i; else if (npicks == 1) q1 = i; else if (npicks == 2) q2 = i; else q3 = i;
                npicks++;
                next += step;
                if (exact_tail) break;
            }
        }
    }
    // The shadow rays, one per iteration (lockstep across lanes): the head entries, then the picks.
    vec3 c = vec3(0.0), utail = vec3(0.0);
    float lit = 0.0, picks = exact_tail ? 0.0 : float(npicks), prev_lit = 0.0;
    int prev_e = -1, hi = 0;
    for (int s = 0; s < heads + npicks; s++) {
        int e;
        bool head = s < heads || exact_tail;
        if (s < heads) {
            for (; hi < n && ((hm >> uint(hi)) & 1u) == 0u; hi++) {}
            e = hi++;
        } else {
            int t = s - heads;
            e = t == 0 ? q0 : t == 1 ? q1 : t == 2 ? q2 : q3;
        }
        if (!head && e == prev_e) { lit += prev_lit; continue; }
        uint k = cid[e] & ~FS_GPU_LNODE_LEAF;
        fs_gpu_path pa = paths_at(r.first + k);
        vec3 Lu; float dl;
        if (pa.light != lcur) { L = lights_at(pa.light); lcur = pa.light; }
        vec3 u = path_phong(pa, L, so, N, V, kd, ks, shininess, Lu, dl) * cw[e];
        bool sl = shadow_lit(poly, so, Lu, dl, pa, -1.0);
        if (head) {
            if (!sl) continue;
            c += u;
            if (cw[e] == 1.0 && k < FS_GPU_MAX_LIGHT_MASK) mask |= 1u << k;
        } else {
            prev_e = e;
            prev_lit = sl ? 1.0 : 0.0;
            lit += prev_lit;
        }
    }
    if (exact_tail || picks == 0.0) return c;
    // The tail's unshadowed estimate (its entries' e, summed in a second pass: no ray).
    for (int i = 0; i < n; i++) {
        if (((hm >> uint(i)) & 1u) != 0u || !(ce[i] > 0.0)) continue;
        uint k = cid[i] & ~FS_GPU_LNODE_LEAF;
        fs_gpu_path pa = paths_at(r.first + k);
        vec3 Lu; float dl;
        if (pa.light != lcur) { L = lights_at(pa.light); lcur = pa.light; }
        utail += path_phong(pa, L, so, N, V, kd, ks, shininess, Lu, dl) * cw[i];
    }
    if (pool) {
        bool served = false;
        for (;;) {
            if (served) break;
            uint lkey = subgroupBroadcastFirst(key), lpoly = subgroupBroadcastFirst(poly);
            vec3 lN = subgroupBroadcastFirst(N);
            bool mine = key == lkey && poly == lpoly && dot(N, lN) > 0.999;
            float gl = subgroupAdd(mine ? lit : 0.0), gp = subgroupAdd(mine ? picks : 0.0);
            if (mine) { lit = gl; picks = gp; served = true; }
        }
    }
    return c + utail * (lit / picks);
}

// Direct light at p of polytope poly (docs/lighting.md): the exact sum over the paths, or, in the
// fast light mode on a polytope with many paths, a bounded number of shadow rays.
vec3 direct_light(uint poly, uint key, vec3 p, vec3 N, vec3 V, vec3 kd, vec3 ks, float shininess, out uint mask)
{
    mask = 0u;
    if (!HAS(FS_GPU_FEAT_LIGHTS)) return vec3(0.0);
    fs_gpu_path_range r = path_ranges_at(poly);
    vec3 so = p + FS_GPU_SHADOW_OFFSET * N;
    // (Without a polytope of many paths the fast code is compiled out: llvmpipe would run it masked.)
    if (!HAS(FS_GPU_FEAT_MANY_PATHS) || P.light_mode == FS_GPU_LIGHT_EXACT || r.count <= uint(FS_GPU_LIGHT_EXACT_MAX))
        return direct_light_exact(r, poly, so, N, V, kd, ks, shininess, mask);
    if (P.light_mode == FS_GPU_LIGHT_TREE) return direct_light_tree(r, poly, key, so, N, V, kd, ks, shininess, mask);
    return direct_light_fast(r, poly, key, so, N, V, kd, ks, shininess, mask);
}

// Surface at a hit: unit normal facing the ray, material, id surface, checker parity.
void surface_at(uint poly, uint hit_kind, uint hit_index, uint hit_tri, vec3 p, vec3 d,
                out vec3 N, out uint mat, out uint surface, out uint parity)
{
    fs_gpu_polytope pt = polytopes_at(poly);
    uint tex_axis = 0u;
    parity = 0u;
    bool facet_hit = !(HAS(FS_GPU_FEAT_DYNAMIC) && hit_kind == 3u) && (hit_kind == 1u || !HAS(FS_GPU_FEAT_OBJECTS));
    if (HAS(FS_GPU_FEAT_DYNAMIC) && hit_kind == 3u) {
        fs_gpu_dyn_sphere ds = dyn_spheres[hit_index];
        N = normalize(p - ds.sphere.xyz);
        mat = ds.material;
        surface = FS_GPU_DYN_SURFACE_BASE + hit_index;
    } else if (hit_kind == 1u || !HAS(FS_GPU_FEAT_OBJECTS)) {
        fs_gpu_facet fc = facets_at(pt.first_facet + hit_index);
        N = fc.plane.xyz;
        mat = fc.material;
        surface = FS_ID_FACET_BASE + hit_index;
        tex_axis = fc.tex_axis;
    } else {
        fs_gpu_object ob = objects_at(hit_index);
        mat = ob.material;
        surface = hit_index - pt.first_object;
        if (HAS(FS_GPU_FEAT_SPHERE) && ob.kind == FS_GPU_OBJ_SPHERE) {
            N = normalize(p - ob.a.xyz);
        } else if (HAS(FS_GPU_FEAT_MESH) && ob.kind == FS_GPU_OBJ_MESH) {
            N = mesh_normal(hit_index, hit_tri);
        } else {
            // The box face nearest to the hit point.
            vec3 dl = abs(p - ob.a.xyz), dh = abs(p - ob.b.xyz);
            vec3 dm = min(dl, dh);
            vec3 sgn = mix(vec3(1.0), vec3(-1.0), lessThan(dl, dh));
            if (dm.x <= dm.y && dm.x <= dm.z) N = vec3(sgn.x, 0.0, 0.0);
            else if (dm.y <= dm.z) N = vec3(0.0, sgn.y, 0.0);
            else N = vec3(0.0, 0.0, sgn.z);
        }
    }
    // One material read for every kind of hit (llvmpipe runs each branch above under a mask, so a
    // read in each branch would be one read per branch).
    float scale = materials_at(mat).specular.w;
    if (HAS(FS_GPU_FEAT_CHECKER) && facet_hit && scale > 0.0) {
        vec2 uv = tex_axis == 0u ? p.yz : (tex_axis == 1u ? p.zx : p.xy);
        parity = checker2(uv.x, uv.y, scale);
    }
    if (dot(N, d) > 0.0) N = -N;
    // Objects: the 3-D checker at the hit moved 1e-3 cells into the object (docs/shading.md), so
    // that a face lying on a cell boundary has one parity, not one per rounding of the hit.
    if (hit_kind != 1u && HAS(FS_GPU_FEAT_OBJECTS) && HAS(FS_GPU_FEAT_CHECKER) && scale > 0.0) {
        vec3 q = p - (1e-3 * scale) * N;
        parity = (checker2(q.x, q.y, scale) + uint(int(floor(q.z / scale)))) & 1u;
    }
}

vec3 primary_dir(vec2 pix)
{
    float u = 2.0 * pix.x / float(P.width) - 1.0;
    float v = 1.0 - 2.0 * pix.y / float(P.height);
    return normalize(P.cam_view.xyz - u * P.cam_pos.w * P.cam_left.xyz + v * P.cam_view.w * P.cam_up.xyz);
}

// Cosine-weighted direction about N (m = 3); in the plane z = 0 for m = 2 (flatland Lambert,
// sin(theta) uniform in [-1, 1]). Either way the estimator's weight is the albedo.
vec3 cosine_dir(vec3 N)
{
    float u1 = rnd(), u2 = rnd();
    if (P.m == 2u) {
        vec3 T = vec3(-N.y, N.x, 0.0);
        float st = 2.0 * u1 - 1.0;
        return normalize(sqrt(max(1.0 - st * st, 0.0)) * N + st * T);
    }
    vec3 a = abs(N.x) > 0.5 ? vec3(0.0, 1.0, 0.0) : vec3(1.0, 0.0, 0.0);
    vec3 T = normalize(cross(a, N)), B = cross(N, T);
    float r = sqrt(u1), ph = 6.28318530718 * u2;
    return normalize(r * cos(ph) * T + r * sin(ph) * B + sqrt(max(1.0 - u1, 0.0)) * N);
}

// ---- sky light in the path tracer (docs/shading.md "Sky light") ----
// Next-event estimation toward the skies at a diffuse vertex: one direction from the mixture of the
// polytope's own sky (when sampled) and its neighbours' skies one door away (fs_gpu_sky_source, each
// through its door's map), picked with equal probability; a shadow ray walked with the path's budget
// (through doors too: whichever open side it leaves by, the sky of that polytope is read in its
// frame, as an escaping path would); combined with the cosine-weighted continuation by the power
// heuristic on the mixture's pdf (sky_mis_bsdf weighs the continuation's sky hit), so that no sky
// light is counted twice.
bool sky_can_sample(uint poly)
{
    return HAS(FS_GPU_FEAT_SKY) && P.m == 3u && (skies_at(poly).sampled != 0u || skies_at(poly).nsources != 0u);
}
// The mixture's solid-angle pdf of direction d (unit, poly's frame).
float sky_pdf_mix(uint poly, vec3 d)
{
    fs_gpu_sky k = skies_at(poly);
    uint own = k.sampled != 0u ? 1u : 0u;
    float p = own != 0u ? sky_pdf(poly, d) : 0.0;
    for (uint j = 0u; j < k.nsources; j++) {
        fs_gpu_sky_source src = sky_src_at(k.first_source + j);
        p += sky_pdf(src.poly, normalize(door_dir(doors_at(src.door), d)));
    }
    return p / float(own + k.nsources);
}
vec3 sky_light(uint poly, vec3 p, vec3 N, vec3 kd, float dist, uint crossings, inout uint steps)
{
    fs_gpu_sky k = skies_at(poly);
    uint own = k.sampled != 0u ? 1u : 0u, n = own + k.nsources;
    uint s = min(uint(rnd() * float(n)), n - 1u), src = poly, door = 0xffffffffu;
    if (s >= own) { fs_gpu_sky_source so = sky_src_at(k.first_source + s - own); src = so.poly; door = so.door; }
    vec3 sd; float ps;
    vec2 xi = vec2(rnd(), rnd());
    if (!sky_sample(src, xi, sd, ps)) return vec3(0.0);
    if (door != 0xffffffffu) {
        // back through the door: its linear part is a rotation, so the inverse is the transpose
        fs_gpu_door dr = doors_at(door);
        sd = normalize(dr.row0.xyz * sd.x + dr.row1.xyz * sd.y + dr.row2.xyz * sd.z);
    }
    float c = dot(sd, N);
    if (!(c > 0.0)) return vec3(0.0);
    if (n > 1u) ps = sky_pdf_mix(poly, sd);
    if (!(ps > 0.0)) return vec3(0.0);
    vec3 so = p + FS_GPU_SHADOW_OFFSET * N;
    uint sp = poly, skip = 0xffffffffu, hk, hi, ht; float t;
    walk(so, sd, sp, skip, dist, crossings, steps, hk, hi, ht, t);
    if (!sky_open(hk, sp, hi)) return vec3(0.0);
    float pb = c * (1.0 / 3.14159265359);
    float w = ps * ps / (ps * ps + pb * pb);
    return kd * (c * (1.0 / 3.14159265359) * w / ps) * sky_radiance(sp, sd);
}
float sky_mis_bsdf(uint poly, vec3 d, vec3 N)
{
    float pb = max(dot(d, N), 0.0) * (1.0 / 3.14159265359), ps = sky_pdf_mix(poly, d);
    return pb > 0.0 ? pb * pb / (pb * pb + ps * ps) : 1.0;
}

// One path-tracing sample (docs/lighting.md "Path tracing"): emission at vertices 0..depth, point
// lights by next-event estimation through the light-ray paths at diffuse vertices 0..depth-1,
// continuation by Russian roulette on the albedo (probability q = max(kd), weight kd / q), mirror
// and glass as delta lobes, background radiance when a ray ends on the background (budget or nothing).
vec3 path_sample(vec3 o, vec3 d, out uint id0, inout uint steps)
{
    vec3 L = vec3(0.0), T = vec3(1.0);
    uint poly = P.cam_polytope, skip = 0xffffffffu, crossings = 0u;
    float dist = 0.0;
    float sky_w = 1.0;   // MIS weight of the sky this ray may reach (1: no sky sample was taken for it)
    id0 = FS_ID_BACKGROUND;
    for (uint b = 0u; b <= P.depth; b++) {
        uint hk, hi, ht; float t;
        walk(o, d, poly, skip, dist, crossings, steps, hk, hi, ht, t);
        if (hk == 0u) { L += T * P.background.rgb; break; }
        if (sky_open(hk, poly, hi)) { L += T * sky_w * sky_radiance(poly, d); break; }
        vec3 p = o + t * d;
        vec3 N; uint mat, surf, parity;
        surface_at(poly, hk, hi, ht, p, d, N, mat, surf, parity);
        fs_gpu_material M = materials_at(mat);
        vec3 kd = parity == 1u ? M.checker.rgb : M.diffuse.rgb;
        if (HAS(FS_GPU_FEAT_TEXTURE) && M.optics.z > 0.0) kd *= tex_color(uint(M.optics.z) - 1u, poly, hk, hi, ht, p, d, N, dist + t);
        L += T * M.emission.rgb;
        if (b == 0u) id0 = FS_ID_MAKE(poly, surf, 0u, parity);
        if (b == P.depth) break;
        // Lobe choice with the material's weights: mirror (reflectivity kr), dielectric (transparency
        // kt, objects only: Fresnel-Schlick picks reflection or refraction), else Lambertian. Each
        // lobe is picked with its own weight, so the throughput stays as it is for the delta lobes
        // and the diffuse lobe weighs kd (next-event estimation only on the diffuse lobe).
        float kr = M.emission.w, kt = hk == 2u ? M.optics.x : 0.0;
        float u = rnd();
        if (u < kr + kt) {
            vec3 nd = reflect(d, N);
            vec3 no = p + FS_GPU_SHADOW_OFFSET * N;
            if (u >= kr) {
                vec3 refr;
                float F = fresnel(objects_at(hi), p, d, N, max(M.optics.y, 1.0), refr);
                if (rnd() >= F) { nd = normalize(refr); no = p - FS_GPU_SHADOW_OFFSET * N; }
            }
            o = no; d = nd; skip = 0xffffffffu; sky_w = 1.0;
            continue;
        }
        uint mask;
        L += T * direct_light(poly, surf, p, N, -d, kd, vec3(0.0), 0.0, mask);
        bool nee = sky_can_sample(poly);
        if (nee) L += T * sky_light(poly, p, N, kd, dist, crossings, steps);
        float q = max(kd.r, max(kd.g, kd.b));
        if (!(q > 0.0) || rnd() >= q) break;
        T *= kd / min(q, 1.0);
        o = p + FS_GPU_SHADOW_OFFSET * N;
        d = cosine_dir(N);
        skip = 0xffffffffu;
        sky_w = nee ? sky_mis_bsdf(poly, d, N) : 1.0;
    }
    return L;
}

// lavapipe (llvmpipe) ends every loop of an invocation, silently, once 65535 loop iterations have
// run in total over all its loops (gallivm's LP_MAX_TGSI_LOOP_ITERATIONS; the counter is per SIMD
// group). Run last, this loop of P.loop_probe (2, unknown to the compiler) iterations stops after
// its first one when the counter is spent: the pixel's results may then be cut short, and the host
// is told through FS_GPU_STEPS_LOOP_LIMIT in its steps word (fs_gpu_render warns, or splits more).
uint loop_limit_flag()
{
    uint n = 0u;
    for (uint i = 0u; i < P.loop_probe; i++) n++;
    return n == P.loop_probe ? 0u : FS_GPU_STEPS_LOOP_LIMIT;
}

void main()
{
    // Tile shape: llvmpipe runs a workgroup as SIMD chunks of 8 consecutive invocation indices
    // (8 x 1 pixels with the plain mapping); remapped, each chunk is a 4 x 2 block, whose rays stay
    // together longer (less divergence) and whose shading points are closer (the fast light's pooling).
    uint li = gl_LocalInvocationIndex;
    uvec2 pix = gl_WorkGroupID.xy * uvec2(FS_GPU_LOCAL_X, FS_GPU_LOCAL_Y) +
                uvec2(((li >> 3u) & 1u) * 4u + (li & 3u), (li >> 4u) * 2u + ((li >> 2u) & 1u));
    if (pix.x >= P.width || pix.y >= P.height) return;
    uint idx = pix.y * P.width + pix.x;
    uint mode = SPEC_MODE == FS_GPU_MODE_ANY ? P.mode : SPEC_MODE;
    uint steps = 0u;
    if (HAS(FS_GPU_FEAT_RESIDENCY) && resident[P.cam_polytope] == 0u) {
        out_color[idx] = vec4(P.background.rgb, 1.0);
        out_id[idx] = FS_ID_BACKGROUND;
        out_steps[idx] = 0u;
        return;
    }

    if (mode == FS_GPU_MODE_HIT) {   // the primary hit only (fs_gpu_types.h FS_GPU_MODE_HIT)
        vec3 o = P.cam_pos.xyz, d = primary_dir(vec2(pix) + 0.5);
        uint poly = P.cam_polytope, skip = 0xffffffffu, crossings = 0u, hk, hi, ht;
        float dist = 0.0, t;
        walk(o, d, poly, skip, dist, crossings, steps, hk, hi, ht, t);
        if (sky_open(hk, poly, hi)) hk = 0u;   // an open side: the sky, background as in Phong's id
        bool obj = HAS(FS_GPU_FEAT_OBJECTS) && hk == 2u;
        uint surf = hk == 1u ? FS_ID_FACET_BASE + hi
                  : hk == 3u ? FS_GPU_DYN_SURFACE_BASE + hi : (obj ? hi - polytopes_at(poly).first_object : 0u);
        float len = hk == 0u ? 0.0 : dist + t;
        out_color[idx] = vec4(len, len, len, 1.0);
        out_id[idx] = hk == 0u ? FS_ID_BACKGROUND : FS_ID_MAKE(poly, surf, 0u, 0u);
        out_steps[idx] = steps | loop_limit_flag();
        out_prim[idx] = HAS(FS_GPU_FEAT_MESH) && obj && objects_at(hi).kind == FS_GPU_OBJ_MESH ? ht : FS_GPU_NO_PRIM;
        return;
    }

    if (mode == FS_GPU_MODE_PATH) {
        vec3 sum = vec3(0.0);
        uint id = FS_ID_BACKGROUND;
        for (uint s = 0u; s < P.samples; s++) {
            uint sidx = P.sample_base + s;
            rng_state = pcg(idx ^ pcg(sidx * 9781u + pcg(P.seed + 0x9e3779b9u)));
            // Sample 0 goes through the pixel centre (its primary hit gives the id), later ones jitter.
            vec2 jit = sidx == 0u ? vec2(0.5) : vec2(rnd(), rnd());
            uint id_s;
            sum += path_sample(P.cam_pos.xyz, primary_dir(vec2(pix) + jit), id_s, steps);
            if (sidx == 0u) id = id_s;
        }
        vec4 acc = P.sample_base == 0u ? vec4(0.0) : out_accum[idx];
        acc += vec4(sum, float(P.samples));
        out_accum[idx] = acc;
        out_color[idx] = vec4(acc.rgb / max(acc.w, 1.0), 1.0);
        if (P.sample_base == 0u) { out_id[idx] = id; out_steps[idx] = steps | loop_limit_flag(); out_prim[idx] = FS_GPU_NO_PRIM; }
        else out_steps[idx] |= loop_limit_flag();
        return;
    }

    // The fast light mode's resampling (direct_light_fast) draws from a per-pixel stream: the same
    // pixel and seed give the same picture.
    rng_state = pcg(idx ^ pcg(P.seed + 0x85ebca6bu));

    // A later pass of a split light sum (fs_gpu_params.light_first > 0) adds only its paths' light:
    // the ambient, emission, background and sky terms and the id come from the first pass.
    bool first_pass = P.light_first == 0u;

    // Phong compiled in (the specialized pipeline): one camera ray and no ray stack below, whose
    // dynamically indexed arrays llvmpipe keeps in scratch memory. The same arithmetic as the
    // stack's one entry (weight 1), so the same picture.
    if (SPEC_MODE == FS_GPU_MODE_PHONG) {
        vec3 o = P.cam_pos.xyz, d = primary_dir(vec2(pix) + 0.5), w = vec3(1.0), color = vec3(0.0);
        uint poly = P.cam_polytope, crossings = 0u, skip = 0xffffffffu;
        float dist = 0.0;
        uint hk, hi, ht; float t;
        walk(o, d, poly, skip, dist, crossings, steps, hk, hi, ht, t);
        uint id = FS_ID_BACKGROUND, prim = FS_GPU_NO_PRIM;
        if (hk == 0u) {
            if (first_pass) color += w * P.background.rgb;
        } else if (sky_open(hk, poly, hi)) {
            if (first_pass) color += w * sky_radiance(poly, d);
        } else {
            vec3 p = o + t * d;
            vec3 N; uint mat, surf, parity;
            surface_at(poly, hk, hi, ht, p, d, N, mat, surf, parity);
            fs_gpu_material M = materials_at(mat);
            vec3 kd = parity == 1u ? M.checker.rgb : M.diffuse.rgb;
            if (HAS(FS_GPU_FEAT_TEXTURE) && M.optics.z > 0.0) kd *= tex_color(uint(M.optics.z) - 1u, poly, hk, hi, ht, p, d, N, dist + t);
            uint mask;
            vec3 dl = direct_light(poly, surf, p, N, -d, kd, M.specular.rgb, M.diffuse.w, mask);
            vec3 local = first_pass ? P.ambient.rgb * kd + dl : dl;
            id = FS_ID_MAKE(poly, surf, mask, parity);
            if (HAS(FS_GPU_FEAT_MESH) && hk == 2u && objects_at(hi).kind == FS_GPU_OBJ_MESH) prim = ht;
            color += w * local;
        }
        if (first_pass) {
            out_color[idx] = vec4(color, 1.0);
            out_id[idx] = id;
            out_steps[idx] = steps | loop_limit_flag();
            out_prim[idx] = prim;
        } else {
            out_color[idx] += vec4(color, 0.0);
            out_id[idx] |= id & (FS_U32(0xF) << 12);
            out_steps[idx] |= loop_limit_flag();
        }
        return;
    }

    // Phong and Whitted. Whitted: an explicit stack of rays (no recursion in GLSL); each entry
    // carries its state, the budget used so far, its weight and its generation. Phong: depth 0.
    uint max_gen = mode == FS_GPU_MODE_WHITTED ? min(P.depth, uint(FS_GPU_MAX_DEPTH)) : 0u;
    const int STACK = FS_GPU_MAX_DEPTH + 1;
    vec3 st_o[STACK], st_d[STACK], st_w[STACK];
    uint st_poly[STACK], st_cross[STACK], st_gen[STACK];
    float st_dist[STACK];
    int sp = 0;
    st_o[0] = P.cam_pos.xyz; st_d[0] = primary_dir(vec2(pix) + 0.5); st_w[0] = vec3(1.0);
    st_poly[0] = P.cam_polytope; st_cross[0] = 0u; st_gen[0] = 0u; st_dist[0] = 0.0;
    sp = 1;
    vec3 color = vec3(0.0);
    uint id = FS_ID_BACKGROUND, prim = FS_GPU_NO_PRIM;
    bool primary = true;
    while (sp > 0) {
        sp--;
        vec3 o = st_o[sp], d = st_d[sp], w = st_w[sp];
        uint poly = st_poly[sp], crossings = st_cross[sp], gen = st_gen[sp], skip = 0xffffffffu;
        float dist = st_dist[sp];
        uint hk, hi, ht; float t;
        walk(o, d, poly, skip, dist, crossings, steps, hk, hi, ht, t);
        if (hk == 0u) { if (first_pass) color += w * P.background.rgb; primary = false; continue; }
        if (sky_open(hk, poly, hi)) { if (first_pass) color += w * sky_radiance(poly, d); primary = false; continue; }
        vec3 p = o + t * d;
        vec3 N; uint mat, surf, parity;
        surface_at(poly, hk, hi, ht, p, d, N, mat, surf, parity);
        fs_gpu_material M = materials_at(mat);
        vec3 kd = parity == 1u ? M.checker.rgb : M.diffuse.rgb;
        if (HAS(FS_GPU_FEAT_TEXTURE) && M.optics.z > 0.0) kd *= tex_color(uint(M.optics.z) - 1u, poly, hk, hi, ht, p, d, N, dist + t);
        vec3 V = -d;
        uint mask;
        vec3 dl = direct_light(poly, surf, p, N, V, kd, M.specular.rgb, M.diffuse.w, mask);
        vec3 local = first_pass ? P.ambient.rgb * kd + dl : dl;
        if (primary) { id = FS_ID_MAKE(poly, surf, mask, parity); if (HAS(FS_GPU_FEAT_MESH) && hk == 2u && objects_at(hi).kind == FS_GPU_OBJ_MESH) prim = ht; }
        primary = false;
        if (mode != FS_GPU_MODE_WHITTED) { color += w * local; continue; }
        if (first_pass) local += M.emission.rgb;
        float kr = M.emission.w, kt = hk == 2u ? M.optics.x : 0.0;   // walls do not refract
        if (gen >= max_gen || kr + kt <= 0.0) { color += w * local; continue; }
        // Fresnel (Schlick) for the transparent part.
        vec3 refr = vec3(0.0);
        float F = 1.0;
        if (kt > 0.0) F = fresnel(objects_at(hi), p, d, N, max(M.optics.y, 1.0), refr);
        float w_refl = kr + kt * F, w_refr = kt * (1.0 - F);
        color += w * (1.0 - kr - kt) * local;
        if (w_refl > 0.0 && sp < STACK) {
            st_o[sp] = p + FS_GPU_SHADOW_OFFSET * N; st_d[sp] = reflect(d, N); st_w[sp] = w * w_refl;
            st_poly[sp] = poly; st_cross[sp] = crossings; st_gen[sp] = gen + 1u; st_dist[sp] = dist + t;
            sp++;
        }
        if (w_refr > 0.0 && sp < STACK) {
            st_o[sp] = p - FS_GPU_SHADOW_OFFSET * N; st_d[sp] = normalize(refr); st_w[sp] = w * w_refr;
            st_poly[sp] = poly; st_cross[sp] = crossings; st_gen[sp] = gen + 1u; st_dist[sp] = dist + t;
            sp++;
        }
    }
    if (first_pass) {
        out_color[idx] = vec4(color, 1.0);
        out_id[idx] = id;
        out_steps[idx] = steps | loop_limit_flag();
        out_prim[idx] = prim;
    } else {
        out_color[idx] += vec4(color, 0.0);
        out_id[idx] |= id & (FS_U32(0xF) << 12);   // the light mask bits (FS_ID_LIGHTMASK) of this pass's slots
        out_steps[idx] |= loop_limit_flag();
    }
}
