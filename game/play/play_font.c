/* play_font.c - the HUD's font table: the engine's 5x7 bitmap font (fs_plot.h) for ASCII 0..127,
 * handed to the presenter, which draws it on the device (present.comp). */
#include <ctype.h>

#include "fs_plot.h"
#include "play_local.h"

/* The engine's one 5x7 font (engine/plot fs_font_rows); lower case as capitals except 'x', which
 * has its own glyph; a character without a glyph is blank. */
static const unsigned char *play__rows(char c)
{
    static const unsigned char blank[7] = { 0 };
    if (c != 'x') c = (char)toupper((unsigned char)c);
    const unsigned char *rows = fs_font_rows(c);
    return rows ? rows : blank;
}

int play_text_width(const char *s, int scale) { return (int)strlen(s) * 6 * scale; }

const unsigned char (*play_font_table(void))[7]
{
    static unsigned char table[128][7];
    static bool made;
    if (!made) {
        for (int c = 0; c < 128; c++) {
            /* lower case as capitals, except 'x' which has its own glyph (as play__rows does) */
            const unsigned char *rows = play__rows((char)c);
            memcpy(table[c], rows, 7);
        }
        made = true;
    }
    return (const unsigned char(*)[7])table;
}
