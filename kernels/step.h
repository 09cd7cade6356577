/* kernels/step.h: RecurDyn's STEP function, shared by the engine (prescribed motion, src/core/core.h)
 * and the kernels (penalty damping ramp, motor speed profile), so that one cubic serves both.
 */
#ifndef TD_STEP_H
#define TD_STEP_H

/* RecurDyn's STEP: cubic smooth step from v0 at t <= t0 to v1 at t >= t1 (C1-continuous). */
static inline double td_step(double t, double t0, double v0, double t1, double v1)
{
    if (t <= t0) return v0;
    if (t >= t1) return v1;
    double s = (t - t0) / (t1 - t0);
    return v0 + (v1 - v0) * s * s * (3.0 - 2.0 * s);
}
/* Time derivative of td_step. */
static inline double td_step_rate(double t, double t0, double v0, double t1, double v1)
{
    if (t <= t0 || t >= t1) return 0.0;
    double s = (t - t0) / (t1 - t0);
    return (v1 - v0) * 6.0 * s * (1.0 - s) / (t1 - t0);
}

#endif
