/* test_plot.c - the canvas primitives, the font and a line plot, checked on pixels. */
#include <stdlib.h>
#include "fs_plot.h"
#include "fs_test.h"

static uint32_t px(const fs_canvas *c, int x, int y)
{
    const uint8_t *p = c->rgb + 3 * (y * c->w + x);
    return (uint32_t)p[0] << 16 | (uint32_t)p[1] << 8 | p[2];
}

int main(void)
{
    fs_canvas *c = fs_canvas_create(100, 80, 0xFFFFFF);
    CHECK(c != NULL);
    fs_canvas_line(c, 10, 10, 90, 10, 0xFF0000, 1);
    CHECK_EQ_INT(px(c, 50, 10), 0xFF0000);
    CHECK_EQ_INT(px(c, 50, 11), 0xFFFFFF);
    double sq[8] = { 20, 20, 60, 20, 60, 60, 20, 60 };
    fs_canvas_polygon(c, 4, sq, 0x0000FF, 1.0);
    CHECK_EQ_INT(px(c, 40, 40), 0x0000FF);
    CHECK_EQ_INT(px(c, 70, 40), 0xFFFFFF);
    int w = fs_canvas_text(c, 0, 70, "1E-3", 0x000000, 1);
    CHECK_EQ_INT(w, 24);
    int dark = 0;
    for (int y = 70; y < 77; y++)
        for (int x = 0; x < 24; x++) dark += px(c, x, y) == 0;
    CHECK(dark > 10);
    fs_canvas_destroy(c);

    /* a plot: the curve's first sample lies above its last one (decreasing data) */
    fs_canvas *p = fs_canvas_create(400, 300, 0xFFFFFF);
    double y[50];
    for (int i = 0; i < 50; i++) y[i] = exp(-0.2 * i);
    fs_plot_series s = { "decay", 0xD03030, 50, NULL, y };
    fs_plot_desc d = { "TITLE", "STEP", "VALUE", true, 1, &s };
    fs_plot_lines(p, &d);
    int first = -1, last = -1;
    for (int yy = 0; yy < 300; yy++) {
        if (px(p, 80, yy) == 0xD03030 && first < 0) first = yy;
        if (px(p, 382, yy) == 0xD03030) last = yy;
    }
    CHECK(first >= 0 && last >= 0 && first < last);
    fs_canvas_destroy(p);
    return TEST_RESULT();
}
