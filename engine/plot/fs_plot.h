/* fs_plot.h - a small RGB canvas for figures: lines, filled polygons, a built-in 5x7 bitmap font,
 * line plots with axes, ticks, labels and a legend (Fig. 15), and a projection of polygons and
 * edges from R^n for pictures of concatenated polytopes. The caller writes the PNG (fs_image).
 * Coordinates are pixels, origin top left; colours are 0xRRGGBB. */
#ifndef FS_PLOT_H
#define FS_PLOT_H

#include <stdbool.h>
#include <stdint.h>

typedef struct fs_canvas {
    int w, h;
    uint8_t *rgb;
} fs_canvas;

fs_canvas *fs_canvas_create(int w, int h, uint32_t background); /* NULL on failure */
void fs_canvas_destroy(fs_canvas *c);
void fs_canvas_pixel(fs_canvas *c, int x, int y, uint32_t color);
void fs_canvas_line(fs_canvas *c, double x0, double y0, double x1, double y1, uint32_t color, int width);
/* Even-odd scanline fill of a simple polygon; alpha in [0,1] blends over what is there. */
void fs_canvas_polygon(fs_canvas *c, int n, const double *xy, uint32_t color, double alpha);
/* Text in the built-in 5x7 font (ASCII 32..126, lower case drawn as upper), scale >= 1. Returns the width. */
int fs_canvas_text(fs_canvas *c, int x, int y, const char *s, uint32_t color, int scale);
int fs_canvas_text_width(const char *s, int scale);
/* The built-in font itself: the 7 rows of character c (bit 4 the leftmost of 5 columns), NULL when
 * there is no glyph for exactly c (lower case has only 'x'; callers map the rest to capitals). The
 * game's HUD (game/play, drawn on the device by present.comp) uses the same glyphs. */
const uint8_t *fs_font_rows(char c);
/* Vertical text (rotated 90 degrees counter-clockwise), for y axis labels. */
void fs_canvas_text_up(fs_canvas *c, int x, int y, const char *s, uint32_t color, int scale);

typedef struct fs_plot_series {
    const char *name;
    uint32_t color;
    int count;
    const double *x;
    const double *y;
} fs_plot_series;
typedef struct fs_plot_desc {
    const char *title, *xlabel, *ylabel;
    bool log_y; /* log10 axis; values <= 0 are clipped to the smallest positive */
    int nseries;
    const fs_plot_series *series;
} fs_plot_desc;
/* Draws the plot over the whole canvas. x may be NULL (then 0, 1, 2, ...). */
void fs_plot_lines(fs_canvas *c, const fs_plot_desc *d);

/* A picture of polytopes in R^n: projected to 3D by principal components when n > 3, then viewed
 * orthographically from a fixed oblique direction. Polygons (filled, painter's order) and edges. */
typedef struct fs_plot_shape {
    int n; /* dimension of the points */
    int npts;
    const double *pts; /* npts * n */
    bool filled;       /* pts form a planar convex polygon in order */
    int nedges;
    const int *edges; /* pairs of indices into pts (may be 0) */
    uint32_t color;
} fs_plot_shape;
void fs_plot_shapes(fs_canvas *c, int nshapes, const fs_plot_shape *s, const char *title);
/* The same with the projection turned by `turn` radians through the extra dimensions (n > 3: the
 * depth axis rotates into the 4th principal axis, the vertical into the 5th at half the rate) and
 * a frame-independent scale (turn = NAN: fs_plot_shapes). For turntable frame sequences. */
void fs_plot_shapes_turn(fs_canvas *c, int nshapes, const fs_plot_shape *s, const char *title, double turn);

#endif
