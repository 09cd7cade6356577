/* src/sensor/block_average.h: the mean of a correlated time series and its standard error from block
 * averages (Flyvbjerg & Petersen 1989, J. Chem. Phys. 91:461). Consecutive samples of a DEM force
 * signal are strongly correlated, so sigma/sqrt(n) understates the error; the means of long
 * consecutive blocks are nearly independent, and their scatter gives an honest error. Used for the
 * soil-bin blade forces (means over 0.04-0.12 m of travel, issue 3 item 9).
 */
#ifndef TD_BLOCK_AVERAGE_H
#define TD_BLOCK_AVERAGE_H

typedef struct td_block_mean {
    double mean;        /* mean of the samples used (unit of x) */
    double std_error;   /* standard deviation of the block means / sqrt(blocks) (unit of x) */
    int samples;        /* samples used: blocks * (n / blocks), the last n % blocks dropped */
    int blocks;
} td_block_mean;

/* Mean and block standard error of x[0..n-1] with blocks >= 2 equal consecutive blocks. With
   fewer samples than blocks, std_error is NAN. */
td_block_mean block_average(const double *x, int n, int blocks);

#endif
