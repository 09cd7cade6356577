/* src/sensor/block_average.c: block-average mean and standard error (block_average.h). Sums run in
 * sample order, so the result does not depend on how the samples were produced. */
#include "block_average.h"

#include <math.h>

td_block_mean block_average(const double *x, int n, int blocks)
{
    td_block_mean r = {NAN, NAN, 0, blocks};
    if (blocks < 2 || n < blocks) {
        if (n > 0) {
            double s = 0.0;
            for (int i = 0; i < n; ++i) s += x[i];
            r.mean = s / n;
            r.samples = n;
        }
        return r;
    }
    int per = n / blocks;
    double total = 0.0, m[1024];
    if (blocks > 1024) blocks = r.blocks = 1024;
    for (int b = 0; b < blocks; ++b) {
        double s = 0.0;
        for (int i = 0; i < per; ++i) s += x[b * per + i];
        m[b] = s / per;
        total += s;
    }
    r.samples = blocks * per;
    r.mean = total / r.samples;
    double var = 0.0;
    for (int b = 0; b < blocks; ++b) var += (m[b] - r.mean) * (m[b] - r.mean);
    var /= blocks - 1;
    r.std_error = sqrt(var / blocks);
    return r;
}
