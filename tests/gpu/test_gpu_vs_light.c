/* test_gpu_vs_light.c - the GPU Phong with shadow rays (float32) against the intrinsic CPU shadow ray
 * fs_light_visible (double, engine/light) on EVERY demo level, poses or not: here a double-precision
 * intrinsic walker of docs/shading.md traces the primary ray of each pixel, and the hit is shaded by
 * the Phong sum over the light-ray paths of its polytope, each one tested with fs_light_visible
 * (docs/lighting.md). Same criteria as test_gpu_vs_ref: at least 99.5% of the pixels with the same
 * id (light mask included), colour within 2/255 on same-id pixels, where a same-id pixel with a
 * larger colour difference (a path slot >= 4, which the mask cannot show) counts as a mismatch and
 * at most 0.05% of the pixels may be such. Prints the figures per level and view. */
#include <math.h>

#include "fs_level.h"
#include "fs_light.h"
#include "fs_test.h"
#include "gpu_test_util.h"
#include "light_local.h" /* light__nearest_object: the object hits of fs_light_visible */

#define W 160
#define H 90
#define MIN_SAME_ID 0.995
#define COLOR_TOL 2

/* Moller-Trumbore in double (the mesh normal of a hit). */
static bool tri_hit(const fs_tri *t, const double o[3], const double d[3], double *tt)
{
    double e1[3], e2[3], p[3], s[3], q[3];
    fs_v3_sub(t->v[1], t->v[0], e1);
    fs_v3_sub(t->v[2], t->v[0], e2);
    fs_v3_cross(d, e2, p);
    double det = fs_v3_dot(e1, p);
    if (fabs(det) < 1e-15) return false;
    fs_v3_sub(o, t->v[0], s);
    double u = fs_v3_dot(s, p) / det;
    if (u < 0 || u > 1) return false;
    fs_v3_cross(s, e1, q);
    double v = fs_v3_dot(d, q) / det;
    if (v < 0 || u + v > 1) return false;
    *tt = fs_v3_dot(e2, q) / det;
    return *tt > 1e-6;
}

static uint32_t checker2(double a, double b, double s) { return (uint32_t)((long)floor(a / s) + (long)floor(b / s)) & 1u; }

/* One pixel: walk + Phong over paths. Returns the id, writes rgb. */
static uint32_t cpu_pixel(const fs_world *w, const fs_light_paths *lp, const fs_camera *cam, const fs_render_settings *rs,
                          int i, int j, float rgb[3])
{
    double x[3], d[3];
    fs_v3_copy(x, cam->pos);
    fs_camera_ray(cam, w->m, W, H, i + 0.5, j + 0.5, d);
    int poly = cam->polytope, skip = -1, crossings = 0;
    double dist = 0;
    int kind = 0, index = -1; /* 1 wall (facet), 2 object */
    double t = 0;
    for (;;) {
        double to = INFINITY, te = INFINITY;
        int obj = light__nearest_object(w, poly, x, d, 1e-6, INFINITY, &to);
        int facet = fs_polytope_exit(&w->polytopes[poly], x, d, skip, &te);
        if (te < 0) te = 0;
        if (obj >= 0 && (facet < 0 || to < te)) {
            if (dist + to <= rs->max_distance) {
                kind = 2;
                index = obj;
                t = to;
            }
            break;
        }
        if (facet < 0 || dist + te > rs->max_distance) break;
        double xe[3];
        fs_v3_mad(x, d, te, xe);
        int door = fs_world_door_at(w, poly, facet, xe, 1e-6);
        if (door < 0) {
            kind = 1;
            index = facet;
            t = te;
            break;
        }
        if (crossings + 1 > rs->max_crossings) break;
        crossings++;
        dist += te;
        const fs_door *dr = &w->doors[door];
        double nx[3], nd[3];
        fs_door_map_point(dr, xe, nx);
        fs_door_map_dir(dr, d, nd);
        double l = fs_v3_len(nd);
        fs_v3_scale(nd, 1.0 / l, d);
        fs_v3_copy(x, nx);
        poly = dr->to;
        skip = dr->to_facet;
    }
    if (kind == 0) {
        for (int k = 0; k < 3; k++) rgb[k] = rs->background[k];
        return FS_ID_BACKGROUND;
    }
    if (kind == 1 && w->polytopes[poly].sky >= 0 && (w->polytopes[poly].sky_open >> index & 1u)) {
        fs_sky_radiance(w, poly, d, rgb); /* out through an open side: the sky (background id) */
        return FS_ID_BACKGROUND;
    }
    double p[3], N[3];
    fs_v3_mad(x, d, t, p);
    const fs_polytope *pt = &w->polytopes[poly];
    int mat, hit_tri = -1;
    uint32_t surface, parity = 0;
    double scale;
    if (kind == 1) {
        const fs_facet *f = &pt->facets[index];
        fs_v3_copy(N, f->normal);
        mat = f->material;
        surface = FS_ID_FACET_BASE + (uint32_t)index;
        scale = w->materials[mat].checker_scale;
        if (scale > 0) {
            int a = 0;
            for (int k = 1; k < 3; k++)
                if (fabs(f->normal[k]) > fabs(f->normal[a])) a = k;
            parity = a == 0 ? checker2(p[1], p[2], scale) : a == 1 ? checker2(p[2], p[0], scale)
                                                                   : checker2(p[0], p[1], scale);
        }
    } else {
        const fs_object *o = &w->objects[index];
        mat = o->material;
        surface = (uint32_t)(index - pt->first_object);
        if (o->kind == FS_OBJ_SPHERE) {
            fs_v3_sub(p, o->center, N);
        } else if (o->kind == FS_OBJ_MESH) {
            double best = INFINITY;
            N[0] = 0;
            N[1] = 0;
            N[2] = 1;
            for (int k = 0; k < o->tri_count; k++) {
                const fs_tri *tr = &w->tris[o->first_tri + k];
                double tk;
                if (tri_hit(tr, x, d, &tk) && tk < best) {
                    double e1[3], e2[3];
                    best = tk;
                    hit_tri = o->first_tri + k;
                    fs_v3_sub(tr->v[1], tr->v[0], e1);
                    fs_v3_sub(tr->v[2], tr->v[0], e2);
                    fs_v3_cross(e1, e2, N);
                }
            }
        } else {
            double bmin[3], bmax[3];
            fs_v3_copy(bmin, o->bmin);
            fs_v3_copy(bmax, o->bmax);
            if (w->m == 2) {
                bmin[2] = -1;
                bmax[2] = 1;
            }
            double best = INFINITY;
            for (int k = 0; k < 3; k++) {
                double dl = fabs(p[k] - bmin[k]), dh = fabs(p[k] - bmax[k]);
                double dm = dl < dh ? dl : dh;
                if (dm < best) {
                    best = dm;
                    N[0] = N[1] = N[2] = 0;
                    N[k] = dl < dh ? -1 : 1;
                }
            }
        }
        double l = fs_v3_len(N);
        fs_v3_scale(N, 1.0 / l, N);
        scale = w->materials[mat].checker_scale;
        if (scale > 0) {
            /* docs/shading.md: at the hit moved 1e-3 cells into the object (against the normal facing the ray) */
            double sg = fs_v3_dot(N, d) > 0 ? 1 : -1, q[3];
            for (int k = 0; k < 3; k++) q[k] = p[k] + 1e-3 * scale * sg * N[k];
            parity = (checker2(q[0], q[1], scale) + (uint32_t)(long)floor(q[2] / scale)) & 1u;
        }
    }
    if (fs_v3_dot(N, d) > 0) fs_v3_scale(N, -1, N);
    const fs_material *M = &w->materials[mat];
    const float *kd = parity ? M->checker_color : M->diffuse;
    float kd_tex[3];
    if (M->texture > 0) {
        /* textures (docs/shading.md "Textures"): kd times the texel colour at the ray-cone level */
        const fs_texture *tx = &w->textures[M->texture - 1];
        double uv[2] = { 0, 0 }, dens = 0;
        if (kind == 1) {
            double o[3], a[3], b[3], r[3];
            fs_facet_uv_frame(w, poly, index, o, a, b, &dens);
            fs_v3_sub(p, o, r);
            uv[0] = fs_v3_dot(r, a);
            uv[1] = fs_v3_dot(r, b);
        } else if (hit_tri >= 0) {
            fs_tri_uv(&w->tris[hit_tri], p, uv, &dens);
        }
        double spread = 2.0 * tan(0.5 * cam->fov_deg * 3.14159265358979323846 / 180.0) / H;
        float tc[3];
        fs_texture_sample(tx, uv[0], uv[1], fs_texture_level(tx, (dist + t) * spread, dens, fabs(fs_v3_dot(N, d))), tc);
        for (int k = 0; k < 3; k++) kd_tex[k] = kd[k] * tc[k];
        kd = kd_tex;
    }
    double c[3];
    for (int k = 0; k < 3; k++) c[k] = rs->ambient[k] * kd[k];
    uint32_t mask = 0;
    for (int k = 0; k < lp->poly_count[poly]; k++) {
        int path = lp->poly_first[poly] + k;
        double Ip[3], dl;
        if (fs_light_visible(w, lp, path, poly, p, N, Ip, &dl) != FS_LIGHT_LIT) continue;
        if (k < 4) mask |= 1u << k;
        double o[3], L[3];
        fs_v3_mad(p, N, FS_LIGHT_SHADOW_OFFSET, o);
        fs_v3_sub(Ip, o, L);
        fs_v3_scale(L, 1.0 / fs_v3_len(L), L);
        double ndl = fs_v3_dot(N, L);
        const fs_light *li = &w->lights[lp->paths[path].light];
        double att = li->intensity / (1.0 + li->falloff * dl * dl);
        double R[3], V[3];
        for (int q = 0; q < 3; q++) {
            R[q] = 2 * ndl * N[q] - L[q];
            V[q] = -d[q];
        }
        double rv = fs_v3_dot(R, V);
        if (rv < 0) rv = 0;
        double spec = rv > 0 ? pow(rv, M->shininess) : (M->shininess == 0 ? 1.0 : 0.0);
        for (int q = 0; q < 3; q++) c[q] += li->color[q] * att * (kd[q] * ndl + M->specular[q] * spec);
    }
    for (int k = 0; k < 3; k++) rgb[k] = (float)c[k];
    return FS_ID_MAKE(poly, surface, mask, parity);
}

int main(void)
{
    fs_error err = { 0 };
    fs_gpu *g = NULL;
    if (fs_gpu_create(NULL, &g, &err) != FS_OK) {
        gpu_test_print_error("fs_gpu_create", &err);
        return 1;
    }
    char **levels;
    int nlevels = gpu_test_levels(&levels);
    CHECK(nlevels > 0);
    fs_frame *fg = fs_frame_create(W, H), *fc = fs_frame_create(W, H);
    int compared = 0;
    for (int li = 0; li < nlevels; li++) {
        const char *base = gpu_test_basename(levels[li]);
        fs_world *w = NULL;
        if (fs_level_load(levels[li], &w, &err) != FS_OK) {
            gpu_test_print_error(levels[li], &err);
            CHECK(!"level loads");
            continue;
        }
        /* The paths the GPU scene uses: the default, or the fallback budget of fs_gpu_scene_create. */
        fs_light_config cfg = fs_light_config_default();
        fs_light_paths *lp = NULL;
        if (fs_light_paths_build(w, &cfg, &lp, &err) == FS_ERR_LIMIT) {
            cfg.max_crossings = 2;
            cfg.min_attenuation = 1.0 / 256.0;
            CHECK(fs_light_paths_build(w, &cfg, &lp, &err) == FS_OK);
        }
        fs_gpu_scene *s = NULL;
        CHECK(lp && fs_gpu_scene_create_ex(g, w, &cfg, &s, &err) == FS_OK);
        static const double yaws[] = { 0.0, 50.0 };
        for (int v = 0; v < 2 && s && lp; v++) {
            fs_camera cam = gpu_test_turn(&w->camera, w->m, yaws[v]);
            /* the exact sum over the paths (the fast mode is tested against it in test_gpu_light_fast) */
            fs_gpu_render_desc rd = { .camera = &cam, .light = FS_GPU_LIGHT_MODE_EXACT };
            if (fs_gpu_render(s, &rd, fg, NULL, &err) != FS_OK) {
                gpu_test_print_error("gpu", &err);
                CHECK(0);
                break;
            }
            long lit = 0;
            for (int j = 0; j < H; j++)
                for (int i = 0; i < W; i++) {
                    fc->id[j * W + i] = cpu_pixel(w, lp, &cam, &w->render, i, j, &fc->rgb[3 * (j * W + i)]);
                    if (FS_ID_LIGHTMASK(fc->id[j * W + i])) lit++;
                }
            gpu_cmp c = gpu_test_compare(fg, fc, COLOR_TOL);
            double frac = (double)(c.same_id - c.color_bad) / (double)c.pixels;
            printf("%-18s view %+4.0f deg: %d paths, same id %.3f%% (%ld/%ld, %ld lit by a slot < 4), colour on same id: "
                   "max %d/255, mean %.3f/255, %ld over %d/255\n",
                   base, yaws[v], lp->npaths, 100.0 * frac,
                   c.same_id - c.color_bad, c.pixels, lit, c.max_diff, c.mean_diff, c.color_bad, COLOR_TOL);
            CHECK(frac >= MIN_SAME_ID);
            CHECK(c.color_bad * 2000 <= c.pixels);
            compared++;
        }
        fs_gpu_scene_destroy(s);
        fs_light_paths_destroy(lp);
        fs_world_destroy(w);
    }
    CHECK(compared >= 2 * nlevels);
    fs_frame_destroy(fg);
    fs_frame_destroy(fc);
    gpu_test_free_levels(levels, nlevels);
    fs_gpu_destroy(g);
    CHECK_EQ_INT(fs_gpu_validation_message_count(), 0);
    return TEST_RESULT();
}
