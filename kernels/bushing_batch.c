/* kernels/bushing_batch.c: bushing_element over TD_BUSHING_LANES lanes (bushing_batch.h). Built
 * with the vector ISA under the DEM kernels' rule (Makefile: no errno on sqrt, no FP traps, no
 * fused multiply-add), so every lane rounds as the scalar element does. */
#include "bushing_batch.h"

#define lane_v3(a, l) v3((a)[0][l], (a)[1][l], (a)[2][l])
#define lane_put(a, l, v) ((a)[0][l] = (v).x, (a)[1][l] = (v).y, (a)[2][l] = (v).z)

void bushing_lanes(td_bushing_lanes *L)
{
    for (int l = 0; l < TD_BUSHING_LANES; ++l) {
        td_bushing_body a = {lane_v3(L->xa, l), {L->qa[0][l], L->qa[1][l], L->qa[2][l], L->qa[3][l]}, lane_v3(L->va, l),
                             lane_v3(L->wa, l)};
        td_bushing_body b = {lane_v3(L->xb, l), {L->qb[0][l], L->qb[1][l], L->qb[2][l], L->qb[3][l]}, lane_v3(L->vb, l),
                             lane_v3(L->wb, l)};
        td_bushing_frame f = {lane_v3(L->anchor_a, l), lane_v3(L->anchor_b, l), lane_v3(L->axis_a, l),
                              lane_v3(L->axis_b, l),   lane_v3(L->ref_a, l),    lane_v3(L->ref_b, l),
                              L->theta_prev[l],        L->cos_prev[l],          L->sin_prev[l],
                              L->a_is_body[l] != 0.0,  L->b_is_body[l] != 0.0};
        td_bushing_params p = {L->param[0][l], L->param[1][l], L->param[2][l], L->param[3][l], L->param[4][l],
                               L->param[5][l], L->param[6][l], L->param[7][l], L->param[8][l]};
        td_bushing_result r;
        double series = 1.0;
        bushing_element_impl(&p, &a, &b, &f, &r, false, &series);
        lane_put(L->force_a, l, r.force_a);
        lane_put(L->torque_a, l, r.torque_a);
        lane_put(L->force_b, l, r.force_b);
        lane_put(L->torque_b, l, r.torque_b);
        L->theta[l] = r.theta, L->cos_theta[l] = r.cos_theta, L->sin_theta[l] = r.sin_theta;
        L->tension[l] = r.tension, L->pin_torque[l] = r.pin_torque, L->offset[l] = r.offset;
        L->series[l] = series;
    }
}
