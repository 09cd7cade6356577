/* src/mb/element.h: the force-element registry (SPEC 2.4): bushing, revolute and prismatic joints
 * as stiff bushings, tensioner spring, PD motor. One row per kind in src/mb/element.c; the pure
 * force math lives in kernels/ (bushing.h, ...).
 *
 * An element acts between body a and body b (b may be the ground: index -1, anchor_b then a world
 * point). It returns the wrench on each body (force, and torque about that body's centre of
 * mass, world axes); equal and opposite where the element is internal.
 */
#ifndef TD_ELEMENT_H
#define TD_ELEMENT_H

#include "bushing.h"
#include "core/types.h"
#include "jacobian.h"
#include "params.h"

enum { TD_ELEMENT_STATE_MAX = 10, TD_ELEMENT_REPORT_MAX = 4 };

/* A body's kinematic state as an element sees it (world frame; the ground: zero, identity, zero):
   x (m, centre of mass), q (body to world), v (m/s), w (rad/s). The bushing kernel's side. */
typedef td_bushing_body td_kin;

typedef struct td_wrench {
    td_vec3 force;   /* N   */
    td_vec3 torque;  /* N*m about the body's centre of mass */
} td_wrench;

typedef struct td_element {
    char name[TD_NAME_MAX];
    int kind;                       /* index into td_elements */
    int a, b;                       /* body indices; b = -1: the ground */
    td_vec3 anchor_a, anchor_b;     /* m  body frames (anchor_b world when b is the ground) */
    td_vec3 axis_a, axis_b;         /* 1  body frames */
    void *params;                   /* the kind's params struct (owned) */
    double state[TD_ELEMENT_STATE_MAX];    /* kind-defined: rest angle, integrator of a motor, ... */
    double report[TD_ELEMENT_REPORT_MAX];  /* kind-defined outputs, see td_element_info.report */
} td_element;

/* An element's Jacobian is a td_pair_jacobian (kernels/jacobian.h): rows the wrenches on a and b,
   columns the two bodies' positions (K) and velocities (D). */
typedef td_pair_jacobian td_element_jacobian;

typedef struct td_element_info {
    const char *name;               /* JSON "type" value */
    size_t params_size;
    const td_param_desc *desc;
    int desc_count;
    /* called once after world_finalize's assembly, at the initial poses (rest lengths/angles) */
    void (*init)(td_element *e, const td_kin *a, const td_kin *b);
    /* the wrenches at time t (s); also fills e->report */
    void (*force)(td_element *e, const td_kin *a, const td_kin *b, double t, double dt,
                  td_wrench *on_a, td_wrench *on_b);
    /* the derivatives of force's wrenches at the same state, t and dt (e->state as force left it) */
    void (*jacobian)(const td_element *e, const td_kin *a, const td_kin *b, double t, double dt,
                     td_element_jacobian *jac);
    /* sqrt(m/k) over its translational and rotational stiffnesses */
    double (*critical_time)(const td_element *e, double m_eff, double inertia_eff);
    const char *report[TD_ELEMENT_REPORT_MAX];  /* names of report[] entries, e.g. "axial_force" */
    const char *report_unit[TD_ELEMENT_REPORT_MAX];
    const char *doc;
    /* optional, for a kind whose force reads neither t nor dt: force for count elements of this
       kind at once, with the same results as force one by one (the bushing:
       kernels/bushing_batch.c); NULL: one by one */
    void (*force_lanes)(td_element *const es[], const td_kin ka[], const td_kin kb[], int count,
                        td_wrench *const on_a[], td_wrench *const on_b[]);
} td_element_info;

extern const td_element_info td_elements[];
extern const int td_element_count;

int element_find(const char *name);

#endif
