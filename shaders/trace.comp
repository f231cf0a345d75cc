// trace.comp - the GPU tracer: one invocation per pixel, rays carried in each polytope's local
// coordinates (notes/math.md "the gluing map"), one straight step per polytope (paper Section 4):
// nearest object vs exit facet, through a door patch into the glued polytope by its affine
// isometry, stop on a wall or object, Phong with the hit polytope's lights (docs/shading.md).
#version 460
#extension GL_GOOGLE_include_directive : require
#include "fs_gpu_types.h"

layout(local_size_x = FS_GPU_LOCAL_X, local_size_y = FS_GPU_LOCAL_Y) in;

// Scene data, read through NAME_at(i). lavapipe (Mesa 22.3) loads a storage buffer element with a
// divergent index one lane at a time (a loop with branches per dword); a uniform buffer with one
// scalar gather per dword; a uniform texel buffer (RGBA32UI) with one 16-byte gather per vec4. So
// there are three variants of this file (shaders/CMakeLists.txt): FS_SCENE_TEXEL (default: no size
// limit, fastest on lavapipe), FS_SCENE_UBO (each array <= 64 KiB) and plain storage buffers (the
// generic form, kept as a cross-check). The accessors come from the struct field lists.
layout(std140, binding = FS_BIND_PARAMS) uniform ParamsBuf { fs_gpu_params P; };
#if defined(FS_SCENE_TEXEL)
#define FS_SCENE_ARRAY(BIND, T, name, CAP) layout(binding = BIND) uniform usamplerBuffer name##_tb; \
    T name##_at(uint i) { return fs_gpu_fetch_##T(name##_tb, i); }
#elif defined(FS_SCENE_UBO)
#define FS_SCENE_ARRAY(BIND, T, name, CAP) layout(std140, binding = BIND) uniform name##_buf { T name[CAP]; }; \
    T name##_at(uint i) { return name[i]; }
#else
#define FS_SCENE_ARRAY(BIND, T, name, CAP) layout(std430, binding = BIND) readonly buffer name##_buf { T name[]; }; \
    T name##_at(uint i) { return name[i]; }
#endif
FS_SCENE_ARRAY(FS_BIND_POLYTOPES, fs_gpu_polytope, polytopes, FS_GPU_UBO_CAP_POLYTOPES)
FS_SCENE_ARRAY(FS_BIND_FACETS, fs_gpu_facet, facets, FS_GPU_UBO_CAP_FACETS)
FS_SCENE_ARRAY(FS_BIND_DOORS, fs_gpu_door, doors, FS_GPU_UBO_CAP_DOORS)
FS_SCENE_ARRAY(FS_BIND_EDGES, fs_gpu_edge, edges, FS_GPU_UBO_CAP_EDGES)
FS_SCENE_ARRAY(FS_BIND_OBJECTS, fs_gpu_object, objects, FS_GPU_UBO_CAP_OBJECTS)
FS_SCENE_ARRAY(FS_BIND_TRIS, fs_gpu_tri, tris, FS_GPU_UBO_CAP_TRIS)
FS_SCENE_ARRAY(FS_BIND_MATERIALS, fs_gpu_material, materials, FS_GPU_UBO_CAP_MATERIALS)
FS_SCENE_ARRAY(FS_BIND_LIGHTS, fs_gpu_light, lights, FS_GPU_UBO_CAP_LIGHTS)
layout(std430, binding = FS_BIND_OUT_COLOR) writeonly buffer OutColorBuf { vec4 out_color[]; };
layout(std430, binding = FS_BIND_OUT_ID) writeonly buffer OutIdBuf { uint out_id[]; };
layout(std430, binding = FS_BIND_OUT_STEPS) writeonly buffer OutStepsBuf { uint out_steps[]; };

const float INF = 1.0 / 0.0;   // +infinity

// What the scene contains (FS_GPU_FEAT_*), a specialization constant set per scene: llvmpipe runs
// both sides of every branch and every loop body at least once under a mask, so code for features
// the scene lacks (meshes, door patches, non-box rooms, ...) would cost time on every step. The
// default (all bits) is the generic shader.
layout(constant_id = 0) const uint FS_FEATURES = 0xffffffffu;
#define HAS(f) ((FS_FEATURES & (f)) != 0u)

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

// Moller-Trumbore.
float hit_tri(vec3 o, vec3 d, uint i)
{
    vec3 e1 = tris_at(i).e1.xyz, e2 = tris_at(i).e2.xyz;
    vec3 p = cross(d, e2);
    float det = dot(e1, p);
    if (abs(det) < 1e-12) return INF;
    float inv_det = 1.0 / det;
    vec3 s = o - tris_at(i).v0.xyz;
    float u = dot(s, p) * inv_det;
    if (u < 0.0 || u > 1.0) return INF;
    vec3 q = cross(s, e1);
    float v = dot(d, q) * inv_det;
    if (v < 0.0 || u + v > 1.0) return INF;
    float t = dot(e2, q) * inv_det;
    return t > FS_GPU_T_MIN ? t : INF;
}

// Nearest hit of object i (INF if none); tri gets the mesh triangle hit.
float hit_object(uint i, vec3 o, vec3 d, vec3 inv, out uint tri)
{
    fs_gpu_object ob = objects_at(i);
    tri = 0u;
    if (!HAS(FS_GPU_FEAT_SPHERE | FS_GPU_FEAT_MESH)) return hit_aabb(o, inv, ob.a.xyz, ob.b.xyz);
    if (HAS(FS_GPU_FEAT_BOX_OBJ) && ob.kind == FS_GPU_OBJ_BOX) return hit_aabb(o, inv, ob.a.xyz, ob.b.xyz);
    if (HAS(FS_GPU_FEAT_SPHERE) && ob.kind == FS_GPU_OBJ_SPHERE) return hit_sphere(o, d, ob.a);
    if (!HAS(FS_GPU_FEAT_MESH)) return INF;
    if (hit_aabb(o, inv, ob.a.xyz, ob.b.xyz) == INF) return INF;
    float best = INF;
    for (uint k = 0u; k < ob.ntris; k++) {
        float t = hit_tri(o, d, ob.first_tri + k);
        if (t < best) { best = t; tri = ob.first_tri + k; }
    }
    return best;
}

vec3 safe_inverse(vec3 d)
{
    return 1.0 / mix(d, vec3(1e-30), equal(d, vec3(0.0)));
}

bool in_patch(fs_gpu_door dr, vec3 x)
{
    for (uint k = 0u; k < dr.nedges; k++) {
        vec4 e = edges_at(dr.first_edge + k).plane;
        if (dot(e.xyz, x) > e.w + FS_GPU_PATCH_TOL) return false;
    }
    return true;
}

// Any object of polytope pt between so and so + len * sd (docs/shading.md: walls never block).
bool occluded(fs_gpu_polytope pt, vec3 so, vec3 sd, float len)
{
    if (!HAS(FS_GPU_FEAT_OBJECTS)) return false;
    vec3 inv = safe_inverse(sd);
    uint tri;
    for (uint k = 0u; k < pt.nobjects; k++)
        if (hit_object(pt.first_object + k, so, sd, inv, tri) < len) return true;
    return false;
}

uint checker2(float a, float b, float s)
{
    return uint(int(floor(a / s)) + int(floor(b / s))) & 1u;
}

void main()
{
    uvec2 pix = gl_GlobalInvocationID.xy;
    if (pix.x >= P.width || pix.y >= P.height) return;
    uint idx = pix.y * P.width + pix.x;

    // Primary ray (Appendix A; docs/shading.md). m = 2: ty = 0, the 1-D view fills every row.
    float u = 2.0 * (float(pix.x) + 0.5) / float(P.width) - 1.0;
    float v = 1.0 - 2.0 * (float(pix.y) + 0.5) / float(P.height);
    vec3 d = normalize(P.cam_view.xyz - u * P.cam_pos.w * P.cam_left.xyz + v * P.cam_view.w * P.cam_up.xyz);
    vec3 o = P.cam_pos.xyz;
    uint poly = P.cam_polytope;
    uint skip = 0xffffffffu;      // the facet the ray entered by
    float dist = 0.0, max_dist = P.cam_up.w;
    uint crossings = 0u, steps = 0u;
    uint hit_kind = 0u;           // 0 background, 1 wall (facet), 2 object
    uint hit_index = 0u, hit_tri_index = 0u;
    float hit_t = 0.0;

    for (;;) {
        steps++;
        fs_gpu_polytope pt = polytopes_at(poly);
        vec3 inv = safe_inverse(d);

        float t_obj = INF;
        uint obj = 0u, obj_tri = 0u;
        for (uint k = 0u; HAS(FS_GPU_FEAT_OBJECTS) && k < pt.nobjects; k++) {
            uint tri;
            float t = hit_object(pt.first_object + k, o, d, inv, tri);
            if (t < t_obj) { t_obj = t; obj = pt.first_object + k; obj_tri = tri; }
        }

        float t_exit = INF;
        uint facet = 0u;
        if (HAS(FS_GPU_FEAT_BOX_ROOM) && (!HAS(FS_GPU_FEAT_GENERAL_ROOM) || pt.box_size.w != 0.0)) {   // FS_GPU_POLY_BOX
            // Box [0,size]: the exit plane on each axis is size where d > 0, 0 where d < 0.
            // (No dynamic vector indexing here: llvmpipe spills it to scratch memory.)
            bvec3 pos = greaterThan(d, vec3(0.0));
            vec3 tt = (mix(vec3(0.0), pt.box_size.xyz, pos) - o) * inv;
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
        t_exit = max(t_exit, 0.0);   // a point a rounding error outside leaves at once

        if (t_obj < t_exit) {
            if (dist + t_obj <= max_dist) { hit_kind = 2u; hit_index = obj; hit_tri_index = obj_tri; hit_t = t_obj; }
            break;
        }
        if (t_exit == INF || dist + t_exit > max_dist) break;

        vec3 x = o + t_exit * d;
        fs_gpu_facet fc = facets_at(pt.first_facet + facet);
        uint door = 0xffffffffu;
        if (!HAS(FS_GPU_FEAT_PATCH | FS_GPU_FEAT_MULTIDOOR)) {
            if (fc.ndoors > 0u) door = fc.first_door;   // every door is one whole facet: no search
        } else {
            for (uint k = 0u; k < fc.ndoors; k++)
                if (in_patch(doors_at(fc.first_door + k), x)) { door = fc.first_door + k; break; }
        }
        if (door == 0xffffffffu) { hit_kind = 1u; hit_index = facet; hit_t = t_exit; break; }
        if (crossings + 1u > P.max_crossings) break;

        crossings++;
        dist += t_exit;
        fs_gpu_door dr = doors_at(door);
        o = vec3(dot(dr.row0.xyz, x) + dr.row0.w, dot(dr.row1.xyz, x) + dr.row1.w, dot(dr.row2.xyz, x) + dr.row2.w);
        d = normalize(vec3(dot(dr.row0.xyz, d), dot(dr.row1.xyz, d), dot(dr.row2.xyz, d)));
        poly = dr.to;
        skip = dr.to_facet;
    }

    vec3 color = P.background.rgb;
    uint id = FS_ID_BACKGROUND;
    if (hit_kind != 0u) {
        fs_gpu_polytope pt = polytopes_at(poly);
        vec3 p = o + hit_t * d;
        vec3 N;
        uint mat, surface, parity = 0u;
        float scale;
        if (hit_kind == 1u || !HAS(FS_GPU_FEAT_OBJECTS)) {
            fs_gpu_facet fc = facets_at(pt.first_facet + hit_index);
            N = fc.plane.xyz;
            mat = fc.material;
            surface = FS_ID_FACET_BASE + hit_index;
            scale = materials_at(mat).specular.w;
            if (HAS(FS_GPU_FEAT_CHECKER) && scale > 0.0) {
                uint a = fc.tex_axis;
                vec2 uv = a == 0u ? p.yz : (a == 1u ? p.zx : p.xy);
                parity = checker2(uv.x, uv.y, scale);
            }
        } else {
            fs_gpu_object ob = objects_at(hit_index);
            mat = ob.material;
            surface = hit_index - pt.first_object;
            if (HAS(FS_GPU_FEAT_SPHERE) && ob.kind == FS_GPU_OBJ_SPHERE) {
                N = normalize(p - ob.a.xyz);
            } else if (HAS(FS_GPU_FEAT_MESH) && ob.kind == FS_GPU_OBJ_MESH) {
                N = normalize(cross(tris_at(hit_tri_index).e1.xyz, tris_at(hit_tri_index).e2.xyz));
            } else {
                // The box face nearest to the hit point.
                vec3 dl = abs(p - ob.a.xyz), dh = abs(p - ob.b.xyz);
                vec3 dm = min(dl, dh);
                vec3 sgn = mix(vec3(1.0), vec3(-1.0), lessThan(dl, dh));
                if (dm.x <= dm.y && dm.x <= dm.z) N = vec3(sgn.x, 0.0, 0.0);
                else if (dm.y <= dm.z) N = vec3(0.0, sgn.y, 0.0);
                else N = vec3(0.0, 0.0, sgn.z);
            }
            scale = materials_at(mat).specular.w;
            if (HAS(FS_GPU_FEAT_CHECKER) && scale > 0.0)
                parity = (checker2(p.x, p.y, scale) + uint(int(floor(p.z / scale)))) & 1u;
        }
        if (dot(N, d) > 0.0) N = -N;

        fs_gpu_material M = materials_at(mat);
        vec3 kd = parity == 1u ? M.checker.rgb : M.diffuse.rgb;
        float shininess = M.diffuse.w;
        vec3 V = -d;
        vec3 c = P.ambient.rgb * kd;
        uint mask = 0u;
        for (uint k = 0u; HAS(FS_GPU_FEAT_LIGHTS) && k < pt.nlights; k++) {
            fs_gpu_light L = lights_at(pt.first_light + k);
            vec3 Ld = L.pos.xyz - p;
            float dl = length(Ld);
            vec3 Lu = Ld / dl;
            float ndl = dot(N, Lu);
            if (!(ndl > 0.0)) continue;
            vec3 so = p + FS_GPU_SHADOW_OFFSET * N;
            vec3 sd = L.pos.xyz - so;
            float sl = length(sd);
            if (occluded(pt, so, sd / sl, sl)) continue;
            if (k < FS_GPU_MAX_LIGHT_MASK) mask |= 1u << k;
            float att = L.color.w / (1.0 + L.pos.w * dl * dl);
            vec3 R = 2.0 * ndl * N - Lu;
            float rv = max(dot(R, V), 0.0);
            float spec = rv > 0.0 ? pow(rv, shininess) : (shininess == 0.0 ? 1.0 : 0.0);
            c += L.color.rgb * att * (kd * ndl + M.specular.rgb * spec);
        }
        color = c;
        id = FS_ID_MAKE(poly, surface, mask, parity);
    }
    out_color[idx] = vec4(color, 1.0);
    out_id[idx] = id;
    out_steps[idx] = steps;
}
