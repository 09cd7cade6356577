/* kernels/bushing_batch.h: bushings TD_BUSHING_LANES at a time (bushing_batch.c). A vehicle's track
 * is a ring of ~60 bushings evaluated at every Newton iteration (a seventh of a weeder step one by
 * one); in lanes the vectoriser runs them side by side. Each lane does exactly bushing_element's
 * arithmetic, with the pin and bending angles by their series only: a lane whose angle needed the
 * atan2 (an increment above 1e-2 rad, or axes bent past 1e-3 rad) has series[l] = 0 and its outputs
 * are not to be used; the caller takes that element through bushing_element instead.
 */
#ifndef TD_BUSHING_BATCH_H
#define TD_BUSHING_BATCH_H

#include "bushing.h"

enum { TD_BUSHING_LANES = 8 };

typedef struct td_bushing_lanes {
    /* in: the two bodies (x, q as w x y z, v, w), the frame, the parameters */
    double xa[3][TD_BUSHING_LANES], qa[4][TD_BUSHING_LANES], va[3][TD_BUSHING_LANES], wa[3][TD_BUSHING_LANES];
    double xb[3][TD_BUSHING_LANES], qb[4][TD_BUSHING_LANES], vb[3][TD_BUSHING_LANES], wb[3][TD_BUSHING_LANES];
    double anchor_a[3][TD_BUSHING_LANES], anchor_b[3][TD_BUSHING_LANES];
    double axis_a[3][TD_BUSHING_LANES], axis_b[3][TD_BUSHING_LANES];
    double ref_a[3][TD_BUSHING_LANES], ref_b[3][TD_BUSHING_LANES];
    double theta_prev[TD_BUSHING_LANES], cos_prev[TD_BUSHING_LANES], sin_prev[TD_BUSHING_LANES];
    double a_is_body[TD_BUSHING_LANES], b_is_body[TD_BUSHING_LANES];  /* 1 or 0 */
    double param[9][TD_BUSHING_LANES];  /* td_bushing_params' fields in their order */
    /* out */
    double force_a[3][TD_BUSHING_LANES], torque_a[3][TD_BUSHING_LANES];
    double force_b[3][TD_BUSHING_LANES], torque_b[3][TD_BUSHING_LANES];
    double theta[TD_BUSHING_LANES], cos_theta[TD_BUSHING_LANES], sin_theta[TD_BUSHING_LANES];
    double tension[TD_BUSHING_LANES], pin_torque[TD_BUSHING_LANES], offset[TD_BUSHING_LANES];
    double series[TD_BUSHING_LANES];  /* 1: the lane's outputs are bushing_element's; 0: use it instead */
} td_bushing_lanes;

/* All TD_BUSHING_LANES lanes (fill unused ones with a copy of a used one). */
void bushing_lanes(td_bushing_lanes *L);

#endif
