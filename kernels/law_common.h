/* kernels/law_common.h: the common interface of the contact laws (SPEC 2.3).
 *
 * A contact law is a pure function of one contact point's state: it reads a td_contact_input,
 * reads and updates its own history slots (declared by the law: e.g. 3 doubles of tangential
 * spring), and writes a td_contact_output. It allocates nothing, touches no globals, does no I/O.
 *
 * Sign conventions (all vectors in world axes):
 *   normal      unit vector pointing from shape a into shape b; the force on b is +fn*normal.
 *   depth       overlap, > 0 when touching.
 *   depth_rate  d(depth)/dt, > 0 while the shapes approach.
 *   v_rel       velocity of b's material point minus a's, at the contact point.
 * The law returns the force on b; a receives the opposite.
 *
 * A material pair may list several laws, applied in order to the same point (SPEC 2.3): a base
 * law (hertz_mindlin, linear, penalty) writes the output from scratch; an added law
 * (cohesion_sjkr, rolling_epsd: td_law_info.adds_to_previous) reads the output written before it
 * and adds to it. So cohesion lowers `normal` (it may go negative: a net pull), and rolling
 * resistance writes `torque` from the normal force and k_t that came before it.
 *
 * Every law also supplies a critical-time estimate sqrt(m/k) for the loader's dt check
 * (SPEC 2.1): a new law cannot skip it because the registry row requires it (src/mb/law.c).
 */
#ifndef TD_LAW_COMMON_H
#define TD_LAW_COMMON_H

#include "mat3.h"

typedef struct td_material {
    double density;         /* kg/m^3 */
    double youngs_modulus;  /* Pa     E */
    double poisson;         /* 1      nu */
} td_material;

typedef struct td_contact_input {
    double depth;       /* m    overlap, > 0 in contact */
    double depth_rate;  /* m/s  > 0 while approaching */
    td_vec3 normal;     /* 1    unit, from a to b */
    td_vec3 v_rel;      /* m/s  velocity of b relative to a at the contact point */
    double m_eff;       /* kg   m_a m_b / (m_a + m_b); the free body's mass against a fixed one */
    double r_eff;       /* m    r_a r_b / (r_a + r_b); radius of curvature for Hertz (flat = inf) */
    double dt;          /* s    time step, for history increments */
    /* read only by the added laws; an engine that lists none may leave them unset */
    td_vec3 w_rel;      /* rad/s angular velocity of b minus a (rolling resistance) */
    double i_eff;       /* kg*m^2 rolling inertia (Ai et al. 2011 eq. 13), 0: no rolling dashpot */
    double area;        /* m^2  contact area (cohesion_sjkr_area); 0: the law takes 2 pi R* d */
    /* read only by laws that limit their dissipative rates to the step (penalty's rate_limit);
       0 = not known (the DEM engine leaves them 0: no limit) */
    double m_normal;    /* kg   effective mass of the two bodies at the point along the normal,
                               rotation included, shared among the points on the busier body */
    double m_tangent;   /* kg   the same along the slip direction v_rel - (v_rel.n) n */
} td_contact_input;

typedef struct td_contact_output {
    td_vec3 force;      /* N    total force on b (normal + tangential), world axes */
    double normal;      /* N    normal force along the normal on b, >= 0 unless cohesion pulls */
    double tangential;  /* N    tangential force magnitude */
    td_vec3 torque;     /* N*m  torque on b from rolling resistance (a receives the opposite), world */
    double k_t;         /* N/m  tangential stiffness the base law used here (0: none; rolling uses it) */
    double limited;     /* 1    rate limits that capped a force at this point this step: 1 the
                               normal dashpot, 2 the friction, 3 both, 0 none (the engine zeroes
                               it before the law runs: laws without a limit skip it) */
} td_contact_output;

/* The derivatives of a law's force on b at one point, for the implicit integrator (SPEC 2.1): the
   law's inputs depth, depth_rate and v_rel are taken as independent (the engine chains them to the
   bodies' coordinates, with depth_rate = -n.v_rel there), history at its value before the call.
   Every base law supplies it; tests/test_jacobians.c checks each against central differences. */
typedef struct td_contact_jacobian {
    td_vec3 dF_ddepth;  /* N/m    dF/d(depth) */
    td_vec3 dF_drate;   /* N*s/m  dF/d(depth_rate) */
    td_mat3 dF_dv;      /* N*s/m  dF/d(v_rel) at fixed depth and depth_rate */
} td_contact_jacobian;

#endif
