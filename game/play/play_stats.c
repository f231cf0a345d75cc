/* play_stats.c - frame timings of `foldspace play` (the exit summary and `--bench`) and the render
 * scale controller. */
#include <stdlib.h>

#include "play_local.h"

void play_stats_push(play_stats *s, const play_frame_stat *f)
{
    if (s->n == s->cap) {
        int cap = s->cap ? 2 * s->cap : 1024;
        play_frame_stat *nf = realloc(s->f, (size_t)cap * sizeof *nf);
        if (!nf) return; /* the summary then leaves out later frames; the game goes on */
        s->f = nf;
        s->cap = cap;
    }
    s->f[s->n++] = *f;
}

void play_stats_device(play_stats *s, const fs_gpu_present_timing *t)
{
    if (!t || !t->valid) return;
    for (int i = s->n - 1; i >= 0 && i >= s->n - 16; i--)
        if (s->f[i].pframe == t->frame) {
            s->f[i].trace_ms = t->trace_ms;
            s->f[i].scale_ms = t->scale_ms;
            s->f[i].host_present_ms += t->wait_ms;
            s->f[i].blit_ms = t->blit_ms;
            s->f[i].hud_ms = t->hud_ms;
            s->f[i].copy_ms = t->copy_ms;
            s->f[i].acquire_ms = t->acquire_ms;
            s->f[i].queue_present_ms = t->present_ms;
            s->f[i].wait_ms = t->wait_ms;
            return;
        }
}

void play_stats_free(play_stats *s)
{
    free(s->f);
    memset(s, 0, sizeof *s);
}

static int stats__cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

static double stats__pct(const double *sorted, int n, double p)
{
    if (n == 0) return 0;
    double k = p * (n - 1);
    int i = (int)k;
    if (i >= n - 1) return sorted[n - 1];
    return sorted[i] + (k - i) * (sorted[i + 1] - sorted[i]);
}

void play_stats_print(const play_stats *s, FILE *out, const char *label, int skip)
{
    if (skip >= s->n) skip = s->n > 1 ? s->n - 1 : 0;
    int n = s->n - skip;
    if (n <= 0) {
        fprintf(out, "%s: no frames\n", label);
        return;
    }
    double *ft = malloc((size_t)n * sizeof *ft);
    if (!ft) return;
    double total = 0, sim = 0, trace = 0, scale = 0, host = 0, px = 0;
    double blit = 0, hud = 0, copy = 0, acq = 0, qp = 0, wait = 0;
    int rmin = 1 << 30, rmax = 0, ticks = 0;
    for (int i = 0; i < n; i++) {
        const play_frame_stat *f = &s->f[skip + i];
        ft[i] = f->frame_ms;
        total += f->frame_ms;
        sim += f->sim_ms;
        trace += f->trace_ms;
        scale += f->scale_ms;
        host += f->host_present_ms;
        blit += f->blit_ms;
        hud += f->hud_ms;
        copy += f->copy_ms;
        acq += f->acquire_ms;
        qp += f->queue_present_ms;
        wait += f->wait_ms;
        ticks += f->ticks;
        px += (double)f->rw * f->rh;
        if (f->rw < rmin) rmin = f->rw;
        if (f->rw > rmax) rmax = f->rw;
    }
    qsort(ft, (size_t)n, sizeof *ft, stats__cmp);
    const play_frame_stat *last = &s->f[s->n - 1];
    fprintf(out, "%s: %d frames in %.2f s: %.1f fps; frame time p50 %.1f ms, p95 %.1f ms, p99 %.1f ms, max %.1f ms\n", label, n,
            total / 1000, total > 0 ? 1000.0 * n / total : 0, stats__pct(ft, n, 0.5), stats__pct(ft, n, 0.95), stats__pct(ft, n, 0.99),
            ft[n - 1]);
    fprintf(out, "%s: output %dx%d, render %dx%d last (width %d..%d, mean %.0f px), %.1f ticks/frame\n", label, s->out_w, s->out_h,
            last->rw, last->rh, rmin, rmax, px / n, (double)ticks / n);
    fprintf(out, "%s: per frame: trace %.1f ms, present %.1f ms (device scale+HUD+copy %.1f, host acquire+present+wait %.1f), "
                 "simulation %.2f ms\n",
            label, trace / n, (scale + host) / n, scale / n, host / n, sim / n);
    fprintf(out, "%s: present split: device upscale %.1f, overlay %.1f, copy %.1f ms; host acquire %.1f, vkQueuePresentKHR %.1f, "
                 "frame-slot wait %.1f, recording %.1f ms\n",
            label, blit / n, hud / n, copy / n, acq / n, qp / n, wait / n, (host - acq - qp - wait) / n);
    free(ft);
}

void play_scaler_init(play_scaler *c, double start, int window_w, bool fixed)
{
    memset(c, 0, sizeof *c);
    c->scale = start;
    c->min_scale = window_w > 64 ? 64.0 / window_w : 1.0;
    c->fixed = fixed;
}

void play_scaler_update(play_scaler *c, const fs_gpu_present_timing *t, double target_fps, int window_w, int window_h)
{
    if (c->fixed || !t || !t->valid || t->render_width <= 0 || !(t->trace_ms > 0)) return;
    double px = (double)t->render_width * t->render_height;
    /* trace time = fixed + px * ns_per_px; the fixed part is small on lavapipe, so one point fits
     * the slope (a running mean over frames, the newest weighing half) */
    double ns = t->trace_ms * 1e6 / px;
    c->ns_per_px = c->ns_per_px > 0 ? 0.5 * c->ns_per_px + 0.5 * ns : ns;
    /* the device does trace and scaling one after the other; 85% of the frame budget for both */
    double budget_ms = 0.85 * 1000.0 / target_fps - t->scale_ms;
    if (budget_ms < 0.1 * 1000.0 / target_fps) budget_ms = 0.1 * 1000.0 / target_fps;
    double want_px = budget_ms * 1e6 / c->ns_per_px;
    double s = sqrt(want_px / ((double)window_w * window_h));
    c->min_scale = window_w > 64 ? 64.0 / window_w : 1.0;
    if (s < c->min_scale) s = c->min_scale;
    if (s > 1.0) s = 1.0;
    /* a dead band of 4% keeps the size still when it is right */
    if (fabs(s - c->scale) > 0.04 * c->scale) c->scale = s;
}
