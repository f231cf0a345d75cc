#version 450
#extension GL_GOOGLE_include_directive : require
#include "fs_table2_types.h"
/* table2.comp - the GPU row of Table 2 (bench/table2.c, docs/smooth.md): one ray forced through N
 * polytope visits of a ring of rooms, as the CPU row. At each visit: the exit facet (one marching step
 * per polytope), optionally the hit test against the room's triangles (Moller-Trumbore, every
 * triangle (mode 1) or through the room's BVH (mode 2), the nearest hit before the exit counted), and the crossing (the door's isometry applied
 * to the exit point and the direction). One invocation carries the ray; its state lives in the State
 * buffer, so the host can split the N visits over many dispatches (lavapipe stops every loop of an
 * invocation after 65535 iterations in all, docs/rendering.md "Loop limit") and the ray continues
 * where the last dispatch left it. Single precision, as trace.comp.
 * Layout (std430, all written by bench/table2.c; the state and door structs: fs_table2_types.h):
 *   planes[room * FS_T2_MAXF + f]: outward normal xyz, offset w (dot(n, x) = w on the facet plane)
 *   doors[room * FS_T2_MAXF + f]: rows 0..2 of the affine isometry room-local -> next-room-local, and
 *       info = (next room, its facet, 1 when the facet has a door, 0)
 *   rooms[room] = (facets, first triangle, triangles, BVH root); tris[3 t + k]: v0, e1 = v1 - v0, e2 = v2 - v0 */
layout(local_size_x = 1) in;

layout(std430, binding = 0) readonly buffer Planes { vec4 planes[]; };
layout(std430, binding = 1) readonly buffer Doors { fs_t2_door doors[]; };
layout(std430, binding = 2) readonly buffer Rooms { uvec4 rooms[]; };
layout(std430, binding = 3) readonly buffer Tris { vec4 tris[]; };
layout(std430, binding = 4) buffer StateBuf { fs_t2_state S; };
/* mode 2: a BVH per room over its triangles (engine/gpu/fs_gpu_bvh.h's builder and node layout: lo.w
 * the left child (the right one next) when hi.w = 0, else the first triangle of a leaf of hi.w, as
 * exact float values; the host rebases both to these global arrays); room r's root: rooms[r].w */
layout(std430, binding = 5) readonly buffer Nodes { vec4 nodes[]; };

/* Moller-Trumbore; best: the nearest t so far (starts at the exit) */
bool tri_hit(uint t, vec3 x, vec3 d, inout float best)
{
    vec3 v0 = tris[3u * t].xyz, e1 = tris[3u * t + 1u].xyz, e2 = tris[3u * t + 2u].xyz;
    vec3 p = cross(d, e2);
    float det = dot(e1, p);
    if (abs(det) < 1e-12) return false;
    float inv = 1.0 / det;
    vec3 s = x - v0;
    float u = dot(s, p) * inv;
    if (u < 0.0 || u > 1.0) return false;
    vec3 q = cross(s, e1);
    float v = dot(d, q) * inv;
    if (v < 0.0 || u + v > 1.0) return false;
    float tt = dot(e2, q) * inv;
    if (tt > 1e-6 && tt < best) {
        best = tt;
        return true;
    }
    return false;
}

void main()
{
    vec3 x = S.pos.xyz, d = S.dir.xyz;
    uint room = S.room;
    int skip = int(S.skip) - 1;
    uint visits = S.visits, crossings = S.crossings, hits = S.hits;
    uint end = min(S.total, visits + S.chunk);
    while (visits < end && S.error == 0u) {
        uvec4 R = rooms[room];
        /* the exit: the smallest t over the facets the ray leaves through */
        float te = 3.4e38;
        int f = -1;
        for (uint k = 0u; k < R.x; k++) {
            if (int(k) == skip) continue;
            vec4 P = planes[room * FS_T2_MAXF + k];
            float dn = dot(P.xyz, d);
            if (dn > 0.0) {
                float t = max((P.w - dot(P.xyz, x)) / dn, 0.0);
                if (t < te) {
                    te = t;
                    f = int(k);
                }
            }
        }
        if (f < 0) {
            S.error = 2u;
            break;
        }
        if (S.mode == 1u) {
            float best = te;
            bool hit = false;
            for (uint t = R.y; t < R.y + R.z; t++) hit = tri_hit(t, x, d, best) || hit;
            hits += hit ? 1u : 0u;
        } else if (S.mode == 2u && R.z > 0u) {
            float best = te;
            bool hit = false;
            vec3 inv = vec3(1.0) / mix(d, vec3(1e-30), lessThan(abs(d), vec3(1e-30)));
            uint stack[32];
            int sp = 0;
            stack[sp++] = R.w;
            while (sp > 0) {
                uint n = stack[--sp];
                vec4 lo = nodes[2u * n], hi = nodes[2u * n + 1u];
                vec3 t0 = (lo.xyz - x) * inv, t1 = (hi.xyz - x) * inv;
                vec3 tn = min(t0, t1), tf = max(t0, t1);
                if (max(max(tn.x, tn.y), max(tn.z, 0.0)) > min(min(tf.x, tf.y), min(tf.z, best))) continue;
                uint first = uint(lo.w);
                if (hi.w == 0.0) {
                    if (sp > 30) {
                        S.error = 3u;
                        break;
                    }
                    stack[sp++] = first;
                    stack[sp++] = first + 1u;
                } else {
                    for (uint t = first; t < first + uint(hi.w); t++) hit = tri_hit(t, x, d, best) || hit;
                }
            }
            hits += hit ? 1u : 0u;
        }
        fs_t2_door D = doors[room * FS_T2_MAXF + uint(f)];
        if (D.info.z == 0u) {
            S.error = 1u;
            break;
        }
        vec3 xe = x + te * d;
        x = vec3(dot(D.row[0].xyz, xe) + D.row[0].w, dot(D.row[1].xyz, xe) + D.row[1].w, dot(D.row[2].xyz, xe) + D.row[2].w);
        d = vec3(dot(D.row[0].xyz, d), dot(D.row[1].xyz, d), dot(D.row[2].xyz, d));
        room = D.info.x;
        skip = int(D.info.y);
        visits++;
        crossings++;
    }
    S.pos = vec4(x, 0.0);
    S.dir = vec4(d, 0.0);
    S.room = room;
    S.skip = uint(skip + 1);
    S.visits = visits;
    S.crossings = crossings;
    S.hits = hits;
}
