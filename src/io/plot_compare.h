/* src/io/plot_compare.h: the overlay plots of `trackdem compare` (gnuplot PNG, like plot.h: no
 * gnuplot, no plots, not an error). The caller writes a whitespace-separated data file (a '#'
 * header line, "NaN" for a missing number, which gnuplot skips) and says which columns to draw.
 */
#ifndef TD_PLOT_COMPARE_H
#define TD_PLOT_COMPARE_H

#include <stdbool.h>

typedef enum td_plot_style {
    TD_PLOT_LINESPOINTS,   /* y at x, joined */
    TD_PLOT_POINTS,        /* y at x */
    TD_PLOT_INTERVAL,      /* a vertical bar from column y to column hi at x (an interval) */
    TD_PLOT_BOXES,         /* a bar from 0 to y */
} td_plot_style;

typedef struct td_plot_curve {
    td_plot_style style;
    int y_col;             /* 1-based data column; the interval's lower end */
    int hi_col;            /* interval: upper end */
    double x_shift;        /* added to x, to set intervals or bars of one x side by side */
    const char *title;
} td_plot_curve;

typedef struct td_plot_compare {
    const char *png;       /* output file */
    const char *data;      /* data file */
    const char *title, *xlabel, *ylabel;
    int x_col;             /* 1-based column of x */
    int label_col;         /* > 0: the x tics are this column's text (categories) */
    const td_plot_curve *curves;
    int curve_count;
} td_plot_compare;

/* Draws one PNG; true when gnuplot made it. */
bool plot_compare(const td_plot_compare *p);

#endif
