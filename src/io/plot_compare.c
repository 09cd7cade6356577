/* src/io/plot_compare.c: gnuplot overlays for `trackdem compare` (plot_compare.h). */
#include "plot_compare.h"

#include <stdio.h>

#include "plot.h"

/* A gnuplot single-quoted string: a quote inside is written twice (X'' stays X''). */
static void gp_string(FILE *g, const char *s)
{
    fputc('\'', g);
    for (; s && *s; ++s) {
        if (*s == '\'') fputc('\'', g);
        fputc(*s, g);
    }
    fputc('\'', g);
}

bool plot_compare(const td_plot_compare *p)
{
    if (!plot_available()) return false;
    FILE *g = popen("gnuplot 2>/dev/null", "w");
    if (!g) return false;
    fprintf(g, "set terminal pngcairo size 1000,600 noenhanced\nset grid\nset key below\nset offsets 0.3, 0.3, 0, 0\n"
               "set boxwidth 0.3\nset style fill solid 0.5 border -1\n");
    const char *const keys[4] = {"output", "title", "xlabel", "ylabel"};
    const char *const vals[4] = {p->png, p->title, p->xlabel, p->ylabel};
    for (int i = 0; i < 4; ++i) {
        fprintf(g, "set %s ", keys[i]);
        gp_string(g, vals[i]);
        fputc('\n', g);
    }
    if (p->label_col > 0) fprintf(g, "set xtics rotate by -30\n");
    /* bars are read against zero */
    for (int i = 0; i < p->curve_count; ++i)
        if (p->curves[i].style == TD_PLOT_BOXES) {
            fprintf(g, "set yrange [0:*]\n");
            break;
        }
    fprintf(g, "plot ");
    for (int i = 0; i < p->curve_count; ++i) {
        const td_plot_curve *c = &p->curves[i];
        char x[64], tic[32] = "";
        snprintf(x, sizeof x, "($%d+%g)", p->x_col, c->x_shift);
        /* the category labels once, from the first curve */
        if (p->label_col > 0 && i == 0) snprintf(tic, sizeof tic, ":xtic(%d)", p->label_col);
        fputs(i ? ", " : "", g);
        gp_string(g, p->data);
        fputc(' ', g);
        switch (c->style) {
        case TD_PLOT_INTERVAL:
            fprintf(g, "using %s:(($%d+$%d)/2):%d:%d%s with yerrorbars lw 2 pt 7 ps 0.6", x, c->y_col, c->hi_col, c->y_col,
                    c->hi_col, tic);
            break;
        case TD_PLOT_BOXES:
            fprintf(g, "using %s:%d%s with boxes", x, c->y_col, tic);
            break;
        case TD_PLOT_POINTS:
            fprintf(g, "using %s:%d%s with points pt 7 ps 1.5", x, c->y_col, tic);
            break;
        case TD_PLOT_LINESPOINTS:
            fprintf(g, "using %s:%d%s with linespoints lw 2 pt 7", x, c->y_col, tic);
            break;
        }
        fputs(" title ", g);
        gp_string(g, c->title);
    }
    fprintf(g, "\n");
    return pclose(g) == 0;
}
