/* fs_plot.c - see fs_plot.h. The font is the classic 5x7 dot-matrix set, one byte per row, bit 4
 * leftmost; the game's HUD uses the same one (fs_font_rows). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "fs_plot.h"

static const struct {
    char c;
    uint8_t r[7];
} font[] = {
    { '0', { 14, 17, 19, 21, 25, 17, 14 } }, { '1', { 4, 12, 4, 4, 4, 4, 14 } }, { '2', { 14, 17, 1, 2, 4, 8, 31 } }, { '3', { 31, 2, 4, 2, 1, 17, 14 } }, { '4', { 2, 6, 10, 18, 31, 2, 2 } }, { '5', { 31, 16, 30, 1, 1, 17, 14 } }, { '6', { 6, 8, 16, 30, 17, 17, 14 } }, { '7', { 31, 1, 2, 4, 8, 8, 8 } }, { '8', { 14, 17, 17, 14, 17, 17, 14 } }, { '9', { 14, 17, 17, 15, 1, 2, 12 } }, { 'A', { 14, 17, 17, 31, 17, 17, 17 } }, { 'B', { 30, 17, 17, 30, 17, 17, 30 } }, { 'C', { 14, 17, 16, 16, 16, 17, 14 } }, { 'D', { 28, 18, 17, 17, 17, 18, 28 } }, { 'E', { 31, 16, 16, 30, 16, 16, 31 } }, { 'F', { 31, 16, 16, 30, 16, 16, 16 } }, { 'G', { 14, 17, 16, 23, 17, 17, 15 } }, { 'H', { 17, 17, 17, 31, 17, 17, 17 } }, { 'I', { 14, 4, 4, 4, 4, 4, 14 } }, { 'J', { 7, 2, 2, 2, 2, 18, 12 } }, { 'K', { 17, 18, 20, 24, 20, 18, 17 } }, { 'L', { 16, 16, 16, 16, 16, 16, 31 } }, { 'M', { 17, 27, 21, 21, 17, 17, 17 } }, { 'N', { 17, 17, 25, 21, 19, 17, 17 } }, { 'O', { 14, 17, 17, 17, 17, 17, 14 } }, { 'P', { 30, 17, 17, 30, 16, 16, 16 } }, { 'Q', { 14, 17, 17, 17, 21, 18, 13 } }, { 'R', { 30, 17, 17, 30, 20, 18, 17 } }, { 'S', { 15, 16, 16, 14, 1, 1, 30 } }, { 'T', { 31, 4, 4, 4, 4, 4, 4 } }, { 'U', { 17, 17, 17, 17, 17, 17, 14 } }, { 'V', { 17, 17, 17, 17, 17, 10, 4 } }, { 'W', { 17, 17, 17, 21, 21, 21, 10 } }, { 'X', { 17, 17, 10, 4, 10, 17, 17 } }, { 'Y', { 17, 17, 17, 10, 4, 4, 4 } }, { 'Z', { 31, 1, 2, 4, 8, 16, 31 } }, { '.', { 0, 0, 0, 0, 0, 12, 12 } }, { ',', { 0, 0, 0, 0, 12, 4, 8 } }, { '-', { 0, 0, 0, 31, 0, 0, 0 } }, { '+', { 0, 4, 4, 31, 4, 4, 0 } }, { '(', { 2, 4, 8, 8, 8, 4, 2 } }, { ')', { 8, 4, 2, 2, 2, 4, 8 } }, { ':', { 0, 12, 12, 0, 12, 12, 0 } }, { '/', { 0, 1, 2, 4, 8, 16, 0 } }, { '%', { 24, 25, 2, 4, 8, 19, 3 } }, { '=', { 0, 0, 31, 0, 31, 0, 0 } }, { '_', { 0, 0, 0, 0, 0, 0, 31 } }, { '^', { 4, 10, 17, 0, 0, 0, 0 } }, { '[', { 14, 8, 8, 8, 8, 8, 14 } }, { ']', { 14, 2, 2, 2, 2, 2, 14 } }, { '#', { 10, 10, 31, 10, 31, 10, 10 } }, { '*', { 0, 4, 21, 14, 21, 4, 0 } }, { '<', { 2, 4, 8, 16, 8, 4, 2 } }, { '>', { 8, 4, 2, 1, 2, 4, 8 } }, { '!', { 4, 4, 4, 4, 4, 0, 4 } }, { '?', { 14, 17, 1, 2, 4, 0, 4 } }, { '\'', { 4, 4, 8, 0, 0, 0, 0 } }, { '"', { 10, 10, 0, 0, 0, 0, 0 } }, { ' ', { 0, 0, 0, 0, 0, 0, 0 } }, { '|', { 4, 4, 4, 4, 4, 4, 4 } }, { 'x', { 0, 0, 17, 10, 4, 10, 17 } }, /* the one lower-case glyph: "640x360" in the HUD */
};

const uint8_t *fs_font_rows(char ch)
{
    for (size_t i = 0; i < sizeof font / sizeof font[0]; i++)
        if (font[i].c == ch) return font[i].r;
    return NULL;
}

/* The canvas draws lower case as capitals (a blank for a character without a glyph). */
static const uint8_t *glyph(char ch)
{
    if (ch >= 'a' && ch <= 'z') ch = (char)(ch - 'a' + 'A');
    return fs_font_rows(ch);
}

fs_canvas *fs_canvas_create(int w, int h, uint32_t bg)
{
    if (w <= 0 || h <= 0 || w > 16384 || h > 16384) return NULL;
    fs_canvas *c = malloc(sizeof *c);
    if (!c) return NULL;
    c->w = w;
    c->h = h;
    c->rgb = malloc((size_t)w * (size_t)h * 3);
    if (!c->rgb) {
        free(c);
        return NULL;
    }
    for (int i = 0; i < w * h; i++) {
        c->rgb[3 * i] = (uint8_t)(bg >> 16);
        c->rgb[3 * i + 1] = (uint8_t)(bg >> 8);
        c->rgb[3 * i + 2] = (uint8_t)bg;
    }
    return c;
}

void fs_canvas_destroy(fs_canvas *c)
{
    if (!c) return;
    free(c->rgb);
    free(c);
}

static void blend(fs_canvas *c, int x, int y, uint32_t col, double a)
{
    if (x < 0 || y < 0 || x >= c->w || y >= c->h) return;
    uint8_t *p = c->rgb + 3 * ((size_t)y * (size_t)c->w + (size_t)x);
    int s[3] = { (int)(col >> 16 & 255), (int)(col >> 8 & 255), (int)(col & 255) };
    for (int k = 0; k < 3; k++) p[k] = (uint8_t)lround(p[k] * (1 - a) + s[k] * a);
}

void fs_canvas_pixel(fs_canvas *c, int x, int y, uint32_t color) { blend(c, x, y, color, 1); }

void fs_canvas_line(fs_canvas *c, double x0, double y0, double x1, double y1, uint32_t color, int width)
{
    if (!isfinite(x0) || !isfinite(y0) || !isfinite(x1) || !isfinite(y1)) return;
    double dx = x1 - x0, dy = y1 - y0, len = fmax(fabs(dx), fabs(dy));
    int steps = (int)fmin(ceil(len), 100000) + 1;
    int r = width > 1 ? width / 2 : 0;
    for (int i = 0; i <= steps; i++) {
        double t = (double)i / steps;
        int x = (int)lround(x0 + t * dx), y = (int)lround(y0 + t * dy);
        for (int a = -r; a <= r; a++)
            for (int b = -r; b <= r; b++) blend(c, x + a, y + b, color, 1);
    }
}

void fs_canvas_polygon(fs_canvas *c, int n, const double *xy, uint32_t color, double alpha)
{
    if (n < 3) return;
    double ymin = INFINITY, ymax = -INFINITY;
    for (int i = 0; i < n; i++) {
        ymin = fmin(ymin, xy[2 * i + 1]);
        ymax = fmax(ymax, xy[2 * i + 1]);
    }
    if (!isfinite(ymin) || !isfinite(ymax)) return;
    int y0 = (int)fmax(0, floor(ymin)), y1 = (int)fmin(c->h - 1, ceil(ymax));
    double *xs = malloc(sizeof(double) * (size_t)n);
    if (!xs) return;
    for (int y = y0; y <= y1; y++) {
        double sy = y + 0.5;
        int k = 0;
        for (int i = 0; i < n; i++) {
            double ax = xy[2 * i], ay = xy[2 * i + 1], bx = xy[2 * ((i + 1) % n)], by = xy[2 * ((i + 1) % n) + 1];
            if ((ay <= sy && by > sy) || (by <= sy && ay > sy)) xs[k++] = ax + (sy - ay) / (by - ay) * (bx - ax);
        }
        for (int i = 1; i < k; i++)
            for (int j = i; j > 0 && xs[j - 1] > xs[j]; j--) {
                double t = xs[j];
                xs[j] = xs[j - 1];
                xs[j - 1] = t;
            }
        for (int i = 0; i + 1 < k; i += 2)
            for (int x = (int)fmax(0, ceil(xs[i] - 0.5)); x <= (int)fmin(c->w - 1, floor(xs[i + 1] - 0.5)); x++) blend(c, x, y, color, alpha);
    }
    free(xs);
}

int fs_canvas_text_width(const char *s, int scale) { return (int)strlen(s) * 6 * scale; }

int fs_canvas_text(fs_canvas *c, int x, int y, const char *s, uint32_t color, int scale)
{
    int x0 = x;
    for (; *s; s++, x += 6 * scale) {
        const uint8_t *g = glyph(*s);
        if (!g) continue;
        for (int r = 0; r < 7; r++)
            for (int b = 0; b < 5; b++)
                if (g[r] >> (4 - b) & 1)
                    for (int a = 0; a < scale; a++)
                        for (int d = 0; d < scale; d++) blend(c, x + b * scale + a, y + r * scale + d, color, 1);
    }
    return x - x0;
}

void fs_canvas_text_up(fs_canvas *c, int x, int y, const char *s, uint32_t color, int scale)
{
    /* character i starts at y - 6*i*scale going up; glyph column b maps to -y, row r to +x */
    for (int i = 0; s[i]; i++) {
        const uint8_t *g = glyph(s[i]);
        if (!g) continue;
        for (int r = 0; r < 7; r++)
            for (int b = 0; b < 5; b++)
                if (g[r] >> (4 - b) & 1)
                    for (int a = 0; a < scale; a++)
                        for (int d = 0; d < scale; d++)
                            blend(c, x + r * scale + d, y - (6 * i + b) * scale - a, color, 1);
    }
}

/* "nice" tick step for a range (1, 2, 5 x 10^k) */
static double nice_step(double range, int target)
{
    double raw = range / target, p = pow(10, floor(log10(raw))), f = raw / p;
    return (f < 1.5 ? 1 : f < 3.5 ? 2
                      : f < 7.5   ? 5
                                  : 10) *
           p;
}

void fs_plot_lines(fs_canvas *c, const fs_plot_desc *d)
{
    int L = 78, R = 16, T = 30, B = 48;
    int pw = c->w - L - R, ph = c->h - T - B;
    double xmin = INFINITY, xmax = -INFINITY, ymin = INFINITY, ymax = -INFINITY, ypos = INFINITY;
    for (int s = 0; s < d->nseries; s++)
        for (int i = 0; i < d->series[s].count; i++) {
            double x = d->series[s].x ? d->series[s].x[i] : i, y = d->series[s].y[i];
            if (!isfinite(x) || !isfinite(y)) continue;
            xmin = fmin(xmin, x);
            xmax = fmax(xmax, x);
            ymin = fmin(ymin, y);
            ymax = fmax(ymax, y);
            if (y > 0) ypos = fmin(ypos, y);
        }
    if (!isfinite(xmin)) {
        xmin = 0;
        xmax = 1;
        ymin = 0;
        ymax = 1;
        ypos = 1;
    }
    if (xmax <= xmin) xmax = xmin + 1;
    bool lg = d->log_y;
    double y0, y1;
    if (lg) {
        if (!isfinite(ypos)) ypos = 1e-12;
        y0 = floor(log10(ypos));
        y1 = ceil(log10(fmax(ymax, ypos * 10)));
        if (y1 <= y0) y1 = y0 + 1;
    } else {
        y0 = fmin(0, ymin);
        y1 = ymax > y0 ? ymax * 1.05 : y0 + 1;
    }
    uint32_t ink = 0x202020, grid = 0xDDDDDD;
#define PX(x) (L + ((x)-xmin) / (xmax - xmin) * pw)
#define PY(v) (T + ph - (((lg ? log10(fmax(v, ypos)) : (v)) - y0) / (y1 - y0)) * ph)
    char buf[64];
    /* y ticks */
    if (lg) {
        int stepd = (int)ceil((y1 - y0) / 8);
        for (double e = y0; e <= y1 + 1e-9; e += stepd) {
            double py = T + ph - (e - y0) / (y1 - y0) * ph;
            fs_canvas_line(c, L, py, L + pw, py, grid, 1);
            snprintf(buf, sizeof buf, "1E%d", (int)e);
            fs_canvas_text(c, L - 6 - fs_canvas_text_width(buf, 1), (int)py - 3, buf, ink, 1);
        }
    } else {
        double st = nice_step(y1 - y0, 6);
        for (double v = ceil(y0 / st) * st; v <= y1 + 1e-12; v += st) {
            double py = PY(v);
            fs_canvas_line(c, L, py, L + pw, py, grid, 1);
            snprintf(buf, sizeof buf, "%g", fabs(v) < 1e-12 * st ? 0.0 : v);
            fs_canvas_text(c, L - 6 - fs_canvas_text_width(buf, 1), (int)py - 3, buf, ink, 1);
        }
    }
    double st = nice_step(xmax - xmin, 8);
    for (double v = ceil(xmin / st) * st; v <= xmax + 1e-12; v += st) {
        double px = PX(v);
        fs_canvas_line(c, px, T, px, T + ph, grid, 1);
        fs_canvas_line(c, px, T + ph, px, T + ph + 4, ink, 1);
        snprintf(buf, sizeof buf, "%g", v);
        fs_canvas_text(c, (int)px - fs_canvas_text_width(buf, 1) / 2, T + ph + 8, buf, ink, 1);
    }
    fs_canvas_line(c, L, T, L, T + ph, ink, 1);
    fs_canvas_line(c, L, T + ph, L + pw, T + ph, ink, 1);
    for (int s = 0; s < d->nseries; s++) {
        const fs_plot_series *se = &d->series[s];
        for (int i = 1; i < se->count; i++) {
            double xa = se->x ? se->x[i - 1] : i - 1, xb = se->x ? se->x[i] : i;
            fs_canvas_line(c, PX(xa), PY(se->y[i - 1]), PX(xb), PY(se->y[i]), se->color, 2);
        }
    }
    if (d->title) fs_canvas_text(c, L + (pw - fs_canvas_text_width(d->title, 2)) / 2, 8, d->title, ink, 2);
    if (d->xlabel) fs_canvas_text(c, L + (pw - fs_canvas_text_width(d->xlabel, 1)) / 2, T + ph + 26, d->xlabel, ink, 1);
    if (d->ylabel) fs_canvas_text_up(c, 8, T + (ph + fs_canvas_text_width(d->ylabel, 1)) / 2, d->ylabel, ink, 1);
    /* legend, top right */
    int lw = 0;
    for (int s = 0; s < d->nseries; s++)
        if (d->series[s].name) lw = fmax(lw, fs_canvas_text_width(d->series[s].name, 1));
    int lx = L + pw - lw - 40, ly = T + 8;
    double box[8] = { lx - 6, ly - 6, lx + lw + 34, ly - 6, lx + lw + 34, ly + 14 * d->nseries, lx - 6, ly + 14 * d->nseries };
    fs_canvas_polygon(c, 4, box, 0xFFFFFF, 0.9);
    for (int s = 0; s < d->nseries; s++) {
        fs_canvas_line(c, lx, ly + 14 * s + 3, lx + 22, ly + 14 * s + 3, d->series[s].color, 2);
        if (d->series[s].name) fs_canvas_text(c, lx + 28, ly + 14 * s, d->series[s].name, ink, 1);
    }
#undef PX
#undef PY
}

typedef struct poly2 {
    double depth;
    int shape;
} poly2;
static int cmp_depth(const void *a, const void *b)
{
    double x = ((const poly2 *)a)->depth, y = ((const poly2 *)b)->depth;
    return x > y ? -1 : x < y;
}

void fs_plot_shapes(fs_canvas *c, int ns, const fs_plot_shape *s, const char *title)
{
    fs_plot_shapes_turn(c, ns, s, title, NAN);
}

void fs_plot_shapes_turn(fs_canvas *c, int ns, const fs_plot_shape *s, const char *title, double turn)
{
    if (ns <= 0) return;
    bool turning = !isnan(turn);
    int n = s[0].n, tot = 0;
    for (int i = 0; i < ns; i++) tot += s[i].npts;
    if (n < 1 || n > 16 || tot == 0) return;
    /* principal axes (power iteration with deflation) when n > 3, the identity otherwise */
    double mean[16] = { 0 }, ax[16][16] = { { 0 } };
    for (int i = 0; i < ns; i++)
        for (int k = 0; k < s[i].npts; k++)
            for (int q = 0; q < n; q++) mean[q] += s[i].pts[k * n + q] / tot;
    int na = n < 3 ? n : 3;
    if (n < 3)
        for (int a = 0; a < na; a++) ax[a][a] = 1; /* n >= 3: principal axes, so the view is never edge-on */
    else {
        double C[16][16] = { { 0 } };
        for (int i = 0; i < ns; i++)
            for (int k = 0; k < s[i].npts; k++)
                for (int p = 0; p < n; p++)
                    for (int q = 0; q < n; q++)
                        C[p][q] += (s[i].pts[k * n + p] - mean[p]) * (s[i].pts[k * n + q] - mean[q]);
        int nax = turning ? n : 3; /* turning needs the axes beyond the third */
        for (int a = 0; a < nax; a++) {
            double v[16];
            for (int q = 0; q < n; q++) v[q] = 1.0 + 0.1 * q + a;
            for (int it = 0; it < 200; it++) {
                double w[16] = { 0 }, l = 0;
                for (int p = 0; p < n; p++)
                    for (int q = 0; q < n; q++) w[p] += C[p][q] * v[q];
                for (int b = 0; b < a; b++) {
                    double d = 0;
                    for (int q = 0; q < n; q++) d += w[q] * ax[b][q];
                    for (int q = 0; q < n; q++) w[q] -= d * ax[b][q];
                }
                for (int q = 0; q < n; q++) l += w[q] * w[q];
                l = sqrt(l);
                if (l < 1e-300) break;
                for (int q = 0; q < n; q++) v[q] = w[q] / l;
            }
            memcpy(ax[a], v, sizeof(double) * (size_t)n);
        }
        /* the turntable: the depth axis turns into the 4th principal axis, and (n >= 5) the
         * vertical one into the 5th at half the rate, so a frame sequence reads the extra
         * dimensions as a rotation */
        if (turning && n > 3)
            for (int r = 0; r < 2 && 3 + r < n; r++) {
                double t = r ? 0.5 * turn : turn, cs = cos(t), sn = sin(t);
                int a = 2 - r, b = 3 + r;
                for (int q = 0; q < n; q++) {
                    double x = ax[a][q], y = ax[b][q];
                    ax[a][q] = cs * x + sn * y;
                    ax[b][q] = -sn * x + cs * y;
                }
            }
    }
    /* oblique view of the 3D coordinates */
    const double yaw = 0.6, pitch = 0.45;
    double bbox[4] = { INFINITY, INFINITY, -INFINITY, -INFINITY };
    double *P = malloc(sizeof(double) * 3 * (size_t)tot);
    if (!P) return;
    int off = 0;
    for (int i = 0; i < ns; i++)
        for (int k = 0; k < s[i].npts; k++, off++) {
            double x3[3] = { 0 };
            for (int a = 0; a < na; a++)
                for (int q = 0; q < n; q++) x3[a] += ax[a][q] * (s[i].pts[k * n + q] - mean[q]);
            double x = cos(yaw) * x3[0] - sin(yaw) * x3[1], y = sin(yaw) * x3[0] + cos(yaw) * x3[1], z = x3[2];
            double sx = x, sy = cos(pitch) * z - sin(pitch) * y, dep = cos(pitch) * y + sin(pitch) * z;
            P[3 * off] = sx;
            P[3 * off + 1] = -sy;
            P[3 * off + 2] = dep;
            bbox[0] = fmin(bbox[0], sx);
            bbox[1] = fmin(bbox[1], -sy);
            bbox[2] = fmax(bbox[2], sx);
            bbox[3] = fmax(bbox[3], -sy);
        }
    if (turning) {
        /* a frame-independent extent (the bounding sphere about the mean), so that turntable
         * frames keep their scale and centre */
        double rad = 0;
        for (int i = 0; i < ns; i++)
            for (int k = 0; k < s[i].npts; k++) {
                double d2 = 0;
                for (int q = 0; q < n; q++) d2 += (s[i].pts[k * n + q] - mean[q]) * (s[i].pts[k * n + q] - mean[q]);
                rad = fmax(rad, sqrt(d2));
            }
        bbox[0] = bbox[1] = -rad;
        bbox[2] = bbox[3] = rad;
    }
    int top = title ? 28 : 8;
    double sc = fmin((c->w - 16) / fmax(bbox[2] - bbox[0], 1e-9), (c->h - top - 8) / fmax(bbox[3] - bbox[1], 1e-9));
    double ox = 8 + (c->w - 16 - sc * (bbox[2] - bbox[0])) / 2 - sc * bbox[0];
    double oy = top + (c->h - top - 8 - sc * (bbox[3] - bbox[1])) / 2 - sc * bbox[1];
    poly2 *order = malloc(sizeof(poly2) * (size_t)ns);
    int *start = malloc(sizeof(int) * (size_t)ns);
    if (!order || !start) {
        free(P);
        free(order);
        free(start);
        return;
    }
    off = 0;
    for (int i = 0; i < ns; i++) {
        start[i] = off;
        double dsum = 0;
        for (int k = 0; k < s[i].npts; k++) dsum += P[3 * (off + k) + 2];
        order[i].depth = s[i].npts ? dsum / s[i].npts : 0;
        order[i].shape = i;
        off += s[i].npts;
    }
    qsort(order, (size_t)ns, sizeof(poly2), cmp_depth);
    for (int oi = 0; oi < ns; oi++) {
        int i = order[oi].shape;
        const fs_plot_shape *sh = &s[i];
        double *xy = malloc(sizeof(double) * 2 * (size_t)(sh->npts + 1));
        if (!xy) continue;
        for (int k = 0; k < sh->npts; k++) {
            xy[2 * k] = ox + sc * P[3 * (start[i] + k)];
            xy[2 * k + 1] = oy + sc * P[3 * (start[i] + k) + 1];
        }
        if (sh->filled) {
            fs_canvas_polygon(c, sh->npts, xy, sh->color, 0.55);
            for (int k = 0; k < sh->npts; k++)
                fs_canvas_line(c, xy[2 * k], xy[2 * k + 1], xy[2 * ((k + 1) % sh->npts)], xy[2 * ((k + 1) % sh->npts) + 1], 0x202020, 1);
        }
        for (int e = 0; e < sh->nedges; e++) {
            int a = sh->edges[2 * e], b = sh->edges[2 * e + 1];
            if (a < 0 || b < 0 || a >= sh->npts || b >= sh->npts) continue;
            fs_canvas_line(c, xy[2 * a], xy[2 * a + 1], xy[2 * b], xy[2 * b + 1], sh->color, 2);
        }
        free(xy);
    }
    if (title) fs_canvas_text(c, 8, 8, title, 0x202020, 1);
    free(P);
    free(order);
    free(start);
}
