/* bvh_embree.c - an independent oracle for the GPU tracer's BVH (docs/rendering.md "Acceleration"):
 * one box room holding one mesh of about 100, 4K, 100K and 870K triangles (a bumpy torus made here,
 * so no mesh file is needed); the same primary rays of a 640x360 camera go through Embree 3 (2
 * threads, rtcIntersect1) and through foldspace's Vulkan tracer in its primary-hit mode
 * (FS_GPU_HIT: the walk to the first hit, no shading, the same work as rtcIntersect1), and the two
 * must agree on hit or miss and on the triangle hit on >= 99.9% of the pixels (the GPU's triangle
 * comes from fs_gpu_render_desc.prim); the hit distances are compared too (largest relative
 * difference printed). The Phong frame (no lights) is timed beside it. Prints the build times, ms
 * per frame, Mrays/s of each and the ratio. Exit status 1 when the agreement is below 99.9% at some
 * size.
 *
 *   ./build/bench/bvh_embree [--size WxH] [--frames N] [--tris N,N,...] [--best]
 *
 * --best reports the fastest of the N frames of each (both sides) instead of the mean: on a loaded
 * machine the fastest frame is the one least disturbed by other processes.
 */
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <embree3/rtcore.h>

#include "fs_gpu_local.h"

static double now_ms(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

/* CPU time of the whole process (every thread: lavapipe's and Embree's workers are ours). On a
 * machine shared with other work, wall time counts the waits for a core; CPU time counts only the
 * work, so its ratio is the one that holds on a quiet machine where both sides keep 2 cores busy. */
static double cpu_ms(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

/* A torus around the y axis through (5, 5, 5), radii 2.6 and 1 with bumps, as a grid of nu x nv
 * quads (2 nu nv triangles). */
static void make_torus(int nu, int nv, double (**verts)[3], int *nverts, int (**tris)[3], int *ntris)
{
    *nverts = nu * nv;
    *ntris = 2 * nu * nv;
    *verts = malloc((size_t)*nverts * sizeof **verts);
    *tris = malloc((size_t)*ntris * sizeof **tris);
    for (int i = 0; i < nu; i++)
        for (int j = 0; j < nv; j++) {
            double u = 2 * M_PI * i / nu, v = 2 * M_PI * j / nv;
            double r = 1.0 + 0.12 * sin(7 * u) * sin(5 * v) + 0.04 * sin(31 * u + 17 * v);
            double R = 2.6 + r * cos(v);
            double *p = (*verts)[i * nv + j];
            p[0] = 5 + R * cos(u);
            p[1] = 5 + r * sin(v);
            p[2] = 5 + R * sin(u);
            int a = i * nv + j, b = ((i + 1) % nu) * nv + j, c = ((i + 1) % nu) * nv + (j + 1) % nv, d = i * nv + (j + 1) % nv;
            int *t = (*tris)[2 * (i * nv + j)];
            t[0] = a;
            t[1] = b;
            t[2] = c;
            t[3] = a;
            t[4] = c;
            t[5] = d;
        }
}

typedef struct ray_job {
    RTCScene scene;
    const float *dirs; /* 3 per pixel */
    float org[3];
    int npix, thread, nthreads;
    uint32_t *prim;
    float *t; /* hit distance, INFINITY on a miss */
} ray_job;

static void *trace_rows(void *arg)
{
    ray_job *j = arg;
    struct RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    for (int i = j->thread; i < j->npix; i += j->nthreads) {
        struct RTCRayHit rh __attribute__((aligned(16)));
        memset(&rh, 0, sizeof rh);
        rh.ray.org_x = j->org[0];
        rh.ray.org_y = j->org[1];
        rh.ray.org_z = j->org[2];
        rh.ray.dir_x = j->dirs[3 * i];
        rh.ray.dir_y = j->dirs[3 * i + 1];
        rh.ray.dir_z = j->dirs[3 * i + 2];
        rh.ray.tnear = FS_GPU_T_MIN;
        rh.ray.tfar = INFINITY;
        rh.ray.mask = 0xFFFFFFFFu;
        rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
        rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
        rtcIntersect1(j->scene, &ctx, &rh);
        j->prim[i] = rh.hit.geomID == RTC_INVALID_GEOMETRY_ID ? FS_GPU_NO_PRIM : rh.hit.primID;
        j->t[i] = rh.hit.geomID == RTC_INVALID_GEOMETRY_ID ? INFINITY : rh.ray.tfar;
    }
    return NULL;
}

static void print_error(const char *what, const fs_error *err)
{
    char msg[1024];
    fs_error_format(err, msg, sizeof msg);
    fprintf(stderr, "bvh_embree: %s: %s\n", what, msg);
}

int main(int argc, char **argv)
{
    int width = 640, height = 360, frames = 3;
    bool best = false;
    int sizes[8] = { 100, 4000, 100000, 870000 }, nsizes = 4;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--size") && i + 1 < argc) {
            if (sscanf(argv[++i], "%dx%d", &width, &height) != 2 || width < 1 || height < 1) {
                fprintf(stderr, "bvh_embree: --size WxH\n");
                return 2;
            }
        } else if (!strcmp(argv[i], "--frames") && i + 1 < argc) {
            frames = atoi(argv[++i]);
            if (frames < 1) {
                fprintf(stderr, "bvh_embree: --frames N >= 1\n");
                return 2;
            }
        } else if (!strcmp(argv[i], "--best")) {
            best = true;
        } else if (!strcmp(argv[i], "--tris") && i + 1 < argc) {
            nsizes = 0;
            for (char *tok = strtok(argv[++i], ","); tok && nsizes < 8; tok = strtok(NULL, ",")) sizes[nsizes++] = atoi(tok);
        } else {
            fprintf(stderr, "usage: bvh_embree [--size WxH] [--frames N] [--tris N,N,...] [--best]\n");
            return 2;
        }
    }
    fs_error err = { 0 };
    fs_gpu *gpu = NULL;
    if (fs_gpu_create(NULL, &gpu, &err) != FS_OK) {
        print_error("no usable Vulkan device", &err);
        return 1;
    }
    RTCDevice dev = rtcNewDevice("threads=2");
    if (!dev) {
        fprintf(stderr, "bvh_embree: rtcNewDevice failed (%d)\n", (int)rtcGetDeviceError(NULL));
        fs_gpu_destroy(gpu);
        return 1;
    }
    printf("bvh_embree: %dx%d primary rays, one mesh in one room; foldspace on %s (primary-hit mode, GPU timestamps, "
           "%s of %d after 1 warm-up; Phong without lights beside it) vs Embree %d.%d (2 threads, rtcIntersect1, wall clock, "
           "%s of %d)\n",
           width, height, fs_gpu_device(gpu)->name, best ? "best" : "mean", frames, RTC_VERSION_MAJOR, RTC_VERSION_MINOR,
           best ? "best" : "mean", frames);
    printf("(cpu: CPU time of the process per frame, all threads; cpu fs/emb = emb cpu / fs cpu, the throughput ratio "
           "on a quiet machine; t diff: largest relative difference of the hit distance where both hit the same triangle)\n");
    printf("%9s %11s %11s %11s %11s %11s %11s %8s %10s %10s %10s %9s %9s %11s %11s\n", "triangles", "fs build", "fs ms", "fs Mrays/s",
           "emb build", "emb ms", "emb Mrays/s", "fs/emb", "fs cpu", "emb cpu", "cpu fs/emb", "agree %", "t diff", "fs ms/log2n",
           "phong ms");
    int rc = 0;
    int npix = width * height;
    float *dirs = malloc((size_t)npix * 3 * sizeof *dirs);
    uint32_t *prim_gpu = malloc((size_t)npix * sizeof *prim_gpu), *prim_emb = malloc((size_t)npix * sizeof *prim_emb);
    float *t_emb = malloc((size_t)npix * sizeof *t_emb);
    fs_frame *frame = fs_frame_create(width, height);
    if (!dirs || !prim_gpu || !prim_emb || !t_emb || !frame) {
        fprintf(stderr, "bvh_embree: out of memory\n");
        return 1;
    }
    for (int si = 0; si < nsizes; si++) {
        int want = sizes[si] < 8 ? 8 : sizes[si];
        /* nu x nv with nu ~ 2.5 nv (the torus is longer round than across) and 2 nu nv ~ want */
        int nv = (int)floor(sqrt(want / 5.0) + 0.5);
        if (nv < 2) nv = 2;
        int nu = (int)floor(want / (2.0 * nv) + 0.5);
        if (nu < 3) nu = 3;
        double(*verts)[3];
        int(*tris)[3], nverts, ntris;
        make_torus(nu, nv, &verts, &nverts, &tris, &ntris);

        fs_world *w = fs_world_create(3);
        fs_material mat = { .name = "m", .diffuse = { 0.7f, 0.7f, 0.7f } };
        int mi, room;
        const double size[3] = { 10, 10, 10 };
        bool ok = fs_world_add_material(w, &mat, &mi, &err) == FS_OK && fs_world_add_box(w, "room", size, mi, &room, &err) == FS_OK &&
                  fs_world_add_mesh(w, room, nverts, (const double(*)[3])verts, ntris, (const int(*)[3])tris, mi, "torus", &err) == FS_OK;
        w->camera = (fs_camera){ .polytope = 0, .pos = { 5, 1.2, 8.8 }, .view = { 0, 3.8, -3.8 }, .up = { 0, 1, 1 }, .fov_deg = 60 };
        ok = ok && fs_world_finalize(w, &err) == FS_OK;
        fs_gpu_scene *scene = NULL;
        double t0 = now_ms();
        ok = ok && fs_gpu_scene_create(gpu, w, &scene, &err) == FS_OK;
        double create_ms = now_ms() - t0;
        if (!ok) {
            print_error("scene", &err);
            rc = 1;
            fs_world_destroy(w);
            free(verts);
            free(tris);
            continue;
        }
        fs_gpu_bvh_stats bs = fs_gpu_scene_bvh_stats(scene);

        /* foldspace: the primary-hit mode (the measured one), then Phong without lights (for reference) */
        fs_gpu_render_desc rd = { .mode = FS_GPU_HIT };
        fs_gpu_stats st;
        double gpu_ms = best ? INFINITY : 0, gpu_cpu = best ? INFINITY : 0, phong_ms = best ? INFINITY : 0;
        for (int pass = 0; pass < 2 && ok; pass++) {
            rd.mode = pass == 0 ? FS_GPU_HIT : FS_GPU_PHONG;
            ok = fs_gpu_render(scene, &rd, frame, &st, &err) == FS_OK; /* warm-up (and the pipeline's compile) */
            for (int f = 0; ok && f < frames; f++) {
                double c0 = cpu_ms();
                ok = fs_gpu_render(scene, &rd, frame, &st, &err) == FS_OK;
                double c = cpu_ms() - c0;
                if (pass == 1) phong_ms = best ? fmin(phong_ms, st.gpu_ms) : phong_ms + st.gpu_ms / frames;
                else if (best) {
                    gpu_ms = fmin(gpu_ms, st.gpu_ms);
                    gpu_cpu = fmin(gpu_cpu, c);
                } else {
                    gpu_ms += st.gpu_ms / frames;
                    gpu_cpu += c / frames;
                }
            }
        }
        rd.mode = FS_GPU_HIT;
        rd.prim = prim_gpu;
        ok = ok && fs_gpu_render(scene, &rd, frame, &st, &err) == FS_OK;
        if (!ok) {
            print_error("render", &err);
            rc = 1;
        }

        /* the same primary directions as trace.comp's primary_dir, from the same frame parameters */
        fs_gpu_params P;
        fs_gpu_params_make(3, 1, &w->camera, &w->render, width, height, FS_GPU_PHONG, &P, &err);
        for (int y = 0; y < height; y++)
            for (int x = 0; x < width; x++) {
                float u = 2.0f * (x + 0.5f) / (float)width - 1.0f, v = 1.0f - 2.0f * (y + 0.5f) / (float)height;
                float d[3] = { P.cam_view.x - u * P.cam_pos.w * P.cam_left.x + v * P.cam_view.w * P.cam_up.x,
                               P.cam_view.y - u * P.cam_pos.w * P.cam_left.y + v * P.cam_view.w * P.cam_up.y,
                               P.cam_view.z - u * P.cam_pos.w * P.cam_left.z + v * P.cam_view.w * P.cam_up.z };
                float len = sqrtf(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
                float *o = &dirs[3 * ((size_t)y * width + x)];
                o[0] = d[0] / len;
                o[1] = d[1] / len;
                o[2] = d[2] / len;
            }

        /* Embree */
        t0 = now_ms();
        RTCScene es = rtcNewScene(dev);
        RTCGeometry geom = rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_TRIANGLE);
        float *vb = rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), (size_t)ntris * 3);
        unsigned *ib = rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), (size_t)ntris);
        /* the world's triangles as the GPU got them (fs_world.tris, in the world's order = primID) */
        for (int k = 0; k < w->ntris; k++)
            for (int c = 0; c < 3; c++) {
                for (int a = 0; a < 3; a++) vb[9 * k + 3 * c + a] = (float)w->tris[k].v[c][a];
                ib[3 * k + c] = (unsigned)(3 * k + c);
            }
        rtcCommitGeometry(geom);
        rtcAttachGeometry(es, geom);
        rtcReleaseGeometry(geom);
        rtcCommitScene(es);
        double emb_build = now_ms() - t0;
        ray_job jobs[2];
        pthread_t th[2];
        double emb_ms = best ? INFINITY : 0, emb_cpu = best ? INFINITY : 0;
        for (int f = 0; f <= frames; f++) {
            t0 = now_ms();
            double c0 = cpu_ms();
            for (int k = 0; k < 2; k++) {
                jobs[k] = (ray_job){ .scene = es, .dirs = dirs, .org = { P.cam_pos.x, P.cam_pos.y, P.cam_pos.z }, .npix = npix, .thread = k, .nthreads = 2, .prim = prim_emb, .t = t_emb };
                pthread_create(&th[k], NULL, trace_rows, &jobs[k]);
            }
            for (int k = 0; k < 2; k++) pthread_join(th[k], NULL);
            double ms = now_ms() - t0, c = cpu_ms() - c0;
            if (f > 0) { /* frame 0: warm-up */
                emb_ms = best ? fmin(emb_ms, ms) : emb_ms + ms / frames;
                emb_cpu = best ? fmin(emb_cpu, c) : emb_cpu + c / frames;
            }
        }
        rtcReleaseScene(es);

        int agree = 0, hits = 0;
        double tdiff = 0;
        for (int i = 0; i < npix; i++) {
            agree += prim_gpu[i] == prim_emb[i];
            hits += prim_emb[i] != FS_GPU_NO_PRIM;
            /* the hit mode's colour is the ray's length to its hit */
            if (prim_gpu[i] == prim_emb[i] && prim_emb[i] != FS_GPU_NO_PRIM)
                tdiff = fmax(tdiff, fabs(frame->rgb[3 * (size_t)i] - t_emb[i]) / t_emb[i]);
        }
        double pct = 100.0 * agree / npix;
        double fs_mrays = npix / (gpu_ms * 1e3), emb_mrays = npix / (emb_ms * 1e3);
        printf("%9d %8.1f ms %8.2f ms %11.3f %8.1f ms %8.2f ms %11.3f %7.2fx %7.1f ms %7.1f ms %9.2fx %9.3f %9.1e %11.3f %8.2f ms\n",
               w->ntris, bs.build_ms, gpu_ms, fs_mrays, emb_build, emb_ms, emb_mrays, fs_mrays / emb_mrays, gpu_cpu, emb_cpu,
               emb_cpu / gpu_cpu, pct, tdiff, gpu_ms / log2((double)w->ntris), phong_ms);
        fprintf(stderr, "bvh_embree: %d triangles: %d of %d pixels on the mesh, scene upload %.1f ms (BVH %.1f ms, %.1f MiB, "
                        "%u nodes, depth %d)\n",
                w->ntris, hits, npix, create_ms, bs.build_ms, bs.bytes / 1048576.0, bs.nodes, bs.max_depth);
        if (tdiff > 1e-3) {
            fprintf(stderr, "bvh_embree: %d triangles: hit distances differ by up to %.2e (relative)\n", w->ntris, tdiff);
            rc = 1;
        }
        if (pct < 99.9) {
            fprintf(stderr, "bvh_embree: %d triangles: only %.3f%% of pixels agree (need 99.9%%)\n", w->ntris, pct);
            rc = 1;
        }
        fs_gpu_scene_destroy(scene);
        fs_world_destroy(w);
        free(verts);
        free(tris);
    }
    rtcReleaseDevice(dev);
    fs_frame_destroy(frame);
    free(dirs);
    free(prim_gpu);
    free(prim_emb);
    free(t_emb);
    fs_gpu_destroy(gpu);
    return rc;
}
