/* src/io/plot_compare.c: gnuplot overlays for `trackdem compare` (plot_compare.h). */
#include "io/plot_compare.h"

#include <stdio.h>

#include "io/plot.h"

bool plot_compare(const td_plot_compare *p)
{
    if (!plot_available()) return false;
    FILE *g = popen("gnuplot 2>/dev/null", "w");
    if (!g) return false;
    fprintf(g, "set terminal pngcairo size 1000,600 noenhanced\nset output '%s'\nset grid\nset key below\n"
               "set title '%s'\nset xlabel '%s'\nset ylabel '%s'\nset offsets 0.3, 0.3, 0, 0\n"
               "set boxwidth 0.3\nset style fill solid 0.5 border -1\n",
            p->png, p->title, p->xlabel, p->ylabel);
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
        fprintf(g, "%s'%s' ", i ? ", " : "", p->data);
        switch (c->style) {
        case TD_PLOT_INTERVAL:
            fprintf(g, "using %s:(($%d+$%d)/2):%d:%d%s with yerrorbars lw 2 pt 0", x, c->y_col, c->hi_col, c->y_col,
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
        fprintf(g, " title '%s'", c->title);
    }
    fprintf(g, "\n");
    return pclose(g) == 0;
}
