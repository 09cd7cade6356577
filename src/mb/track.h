/* src/mb/track.h: the track-system builder (SPEC 2.5): a track system as data (td_track_spec), its
 * layout (pure: checks, closed chain, shoe poses; tested without a world), and track_build, which
 * turns it into bodies, shapes and force elements. Geometry of the wrapped path: src/mb/wrap.h.
 */
#ifndef TD_TRACK_H
#define TD_TRACK_H

#include "core/core.h"
#include "core/types.h"
#include "wrap.h"

struct td_world;

/* ---- the track system as data (SPEC 2.5) ----------------------------------------------------- */

/* Track-system coordinates: the vehicle frame (x forward, y left, z up, from the chassis reference
   point); a track system lies in the plane y = td_track_spec.y. */

typedef enum td_wheel_role {
    TD_WHEEL_ROAD = 0,   /* road wheel / support roller on the bottom run */
    TD_WHEEL_SPROCKET,   /* driven; carries the teeth */
    TD_WHEEL_IDLER,      /* on the tensioner slide */
    TD_WHEEL_UPPER,      /* upper support roller */
    TD_WHEEL_ROLE_COUNT
} td_wheel_role;

typedef struct td_wheel_spec {
    char name[TD_NAME_MAX];
    td_wheel_role role;
    double x, z;          /* m        axle centre, vehicle frame */
    double radius;        /* m        where the shoes' inner face rides */
    double width;         /* m        along the axle, each rim (two rims straddle the guide lugs) */
    double mass;          /* kg       */
    double inertia;       /* kg*m^2   about the axle; 0: a solid disc, m r^2 / 2 */
    double arm_length;    /* m        road wheels: trailing arm, pivot this far ahead; 0: rigid on the frame */
    double arm_stiffness; /* N*m/rad  torsion spring at the arm's pivot */
    double arm_damping;   /* N*m*s/rad */
} td_wheel_spec;

/* One shoe (a rubber-band segment or a steel link): a plate box, grousers under it, guide lugs on
   its inner face. Pins (the bushings' axes) lie pin_depth below the inner face. */
typedef struct td_shoe_spec {
    int count;              /* N shoes */
    double pitch;           /* m   pin to pin at zero bushing force */
    double width;           /* m   across the track */
    double thickness;       /* m   plate (belt body) */
    double pin_depth;       /* m   pin line below the inner face, 0 <= pin_depth <= thickness */
    double mass;            /* kg  per shoe */
    int grouser_count;      /* full-width grousers per shoe, evenly spaced along the pitch */
    double grouser_height;  /* m   below the plate */
    double grouser_length;  /* m   along the track, at the root */
    int lug_count;          /* guide lugs on the inner face: 0 or 1 (centre) */
    double lug_height;      /* m   above the inner face */
    double lug_length;      /* m   along the track */
    double lug_width;       /* m   across the track */
} td_shoe_spec;

/* RecurDyn's track bushing between consecutive shoes: a zero-length spring between the two pin
   markers (so a built stretch is a tension), rotation about the pin axis with a free angle. */
typedef struct td_bushing_spec {
    double stiffness;       /* N/m        translational */
    double damping;         /* N*s/m      */
    double rot_stiffness;   /* N*m/rad    about the pin axis */
    double rot_damping;     /* N*m*s/rad  */
    double tilt_stiffness;  /* N*m/rad    about the other two axes (0: = 100 x rot_stiffness) */
    double tilt_damping;    /* N*m*s/rad  (0: 0.1 of critical for half a shoe) */
    double free_angle;      /* rad        about the pin axis before the spring engages */
} td_bushing_spec;

/* Sprocket teeth: bars across between the two rims, centred on the pitch circle's pin positions,
   engaging the guide lugs (contact geometry, not a kinematic gear). */
typedef struct td_sprocket_spec {
    int teeth;              /* count; the pitch radius must fit: r_pitch = pitch / (2 sin(pi/teeth)) */
    double tooth_height;    /* m   radially, inward from the rim radius (<= lug height) */
    double tooth_thickness; /* m   along the pitch circle (< pitch - lug length) */
} td_sprocket_spec;

/* The idler's slide and preloaded spring. The builder solves the travel at which the shoes close
   and sets the spring's preload so that it balances the pretension there. */
typedef struct td_tensioner_spec {
    double dir_x, dir_z;    /* 1     slide direction in the track plane, the way that lengthens the path */
    double travel_min;      /* m     along dir from the idler's given centre */
    double travel_max;      /* m     */
    double stiffness;       /* N/m   spring rate */
    double damping;         /* N*s/m */
    double carrier_mass;    /* kg    the slide's carriage */
} td_tensioner_spec;

/* The sprocket's motor: speed STEP(t, t0, w0, t1, w1) about the axle (relative to the chassis),
   PD-tracked on the angle lag and the speed error. */
typedef struct td_drive_spec {
    double t0, w0;          /* s, rad/s  */
    double t1, w1;          /* s, rad/s  (w > 0 drives the vehicle forward) */
    double stiffness;       /* N*m/rad   P gain on the angle lag behind the profile */
    double damping;         /* N*m*s/rad D gain on the speed error */
    double torque_max;      /* N*m       motor torque limit, 0 = none */
} td_drive_spec;

/* The holding springs of the wheels' axles (revolute joints to the chassis), of the idler's slide
   and of sprung arms' pivots: stiff against the vehicle's weight, damped so that the chassis does
   not ring on them. */
typedef struct td_axle_spec {
    double stiffness;       /* N/m   default 1e7: 340 kg on six rollers sinks 0.06 mm */
    double damping;         /* N*s/m default 1e3 */
} td_axle_spec;

typedef struct td_track_spec {
    char name[TD_NAME_MAX];
    double y;                          /* m   the track's centre plane, vehicle frame */
    td_wheel_spec wheels[TD_WRAP_MAX];
    int wheel_count;
    td_shoe_spec shoe;
    td_bushing_spec bushing;
    td_sprocket_spec sprocket;
    td_tensioner_spec tensioner;
    td_drive_spec drive;
    td_axle_spec axles;
    double pretension;                 /* N   F_t, the belt tension the track is built at */
    int shoe_material;                 /* world material indices */
    int wheel_material;
} td_track_spec;

/* Zero counts, the tensioner sliding backwards (-x) by up to 0.1 m either way, no drive, axles
   1e7 N/m and 1e3 N*s/m. */
td_track_spec td_track_spec_default(void);

/* What the builder computes before it makes any body: the closed path, the stretched link and one
   pose per shoe. Pure (track_layout reads the spec, writes the layout), so tests check it alone. */
typedef struct td_track_layout {
    td_circle circles[TD_WRAP_MAX];    /* per wheel: pitch circle, idler moved by the travel */
    td_wrap_path path;                 /* the pin path around them */
    double travel;                     /* m    idler travel along the slide */
    double link;                       /* m    pin-to-pin along a straight as built: pitch + F_t / stiffness */
    double *s_pin;                     /* count + 1 path coordinates of the shoes' back pin markers (owned;
                                               s_pin[count]: where the belt closes on s_pin[0]) */
    double *s_front;                   /* count path coordinates of their front pin markers (owned): shoe
                                               k is the chord s_pin[k] -> s_front[k] of length pitch, bushing
                                               k the chord s_front[k] -> s_pin[k + 1] of length F_t / k */
    td_wrap_point *shoe;               /* count shoe poses: middle of its markers and chord direction (owned) */
    double preload;                    /* N    tensioner spring force along dir at the built pose */
    double tooth_phase;                /* rad  angle (from +x towards +z, about the sprocket centre) of
                                               a pin on the sprocket: teeth at phase + 2 pi j / teeth */
    int sprocket, idler;               /* wheel indices */
} td_track_layout;

/* Checks the spec (every refusal names the track and the field) and lays the shoes out. */
td_status track_layout(const td_track_spec *spec, td_track_layout *layout, td_error *err);
void track_layout_free(td_track_layout *layout);

/* ---- building ---------------------------------------------------------------------------------- */

/* Collision categories (td_shape_spec.category/mask) of a tracked vehicle: shoes touch the ground,
   exciters and wheels; wheels touch shoes only; shoes never touch each other (neighbours overlap
   by design at their pins, and the bushings carry what passes between them). */
enum {
    TD_CAT_GROUND = 1u << 0,   /* floor, exciters, soil */
    TD_CAT_SHOE = 1u << 1,
    TD_CAT_WHEEL = 1u << 2,    /* rims and sprocket teeth */
    TD_CAT_CHASSIS = 1u << 3,
};

/* The bushing element's params blob as track_build makes it from b (kind: its element kind), for
   shoes whose smallest principal inertia is i_min (the bending damping's default depends on it);
   td_free it. NULL with err set when this build lacks the kind or a parameter name. Also used by
   `trackdem calibrate --segment`'s shoes (src/study/calibrate_segment.c). */
void *track_bushing_params(const td_bushing_spec *b, double i_min, int *kind, const char *ctx, td_error *err);

enum { TD_SHOE_PARTS_MAX = 8, TD_WHEEL_PARTS_MAX = 2 + 64 };

/* The shoe's convex parts in its pin frame (origin at the middle of the pin line, x along the
   link, z towards the wheels): the plate, the grousers under it, the guide lug on it. Returns the
   part count; materials and filters are set. */
int track_shoe_parts(const td_track_spec *spec, td_shape_spec *parts);

/* A wheel's parts in its body frame (axle along y): one rim, or two straddling the guide lugs, and
   for the sprocket the teeth between them, the first at tooth_phase. Returns the part count. */
int track_wheel_parts(const td_track_spec *spec, int wheel, double tooth_phase, td_shape_spec *parts);

/* Centre of mass (m) and inertia about it (kg*m^2) of count parts of uniform density scaled to a
   total mass (kg), the parts' frames as given. */
void track_parts_mass(const td_shape_spec *parts, int count, double mass, td_vec3 *com, td_mat3 *inertia);

/* The lowest z (m, vehicle frame) of the shoes' grouser tips (or plates) in the laid-out track. */
double track_lowest_point(const td_track_spec *spec, const td_track_layout *layout);

/* What track_build made, for sensors and tests (ids, not pointers: STYLE 3). */
typedef struct td_track_ids {
    td_body_id wheel[TD_WRAP_MAX];
    td_body_id carrier;           /* the idler's slide carriage */
    td_body_id *shoe;             /* count (owned) */
    int shoe_count;
    td_element_id *bushing;       /* count: bushing k joins shoe k (front pin) to shoe k+1 (back pin) */
    td_element_id motor;          /* the sprocket's drive */
    td_element_id spring;         /* the tensioner spring */
    td_track_layout layout;       /* the layout it was built from (owned) */
} td_track_ids;

/* Builds the track system in the world: frame is the vehicle frame's world pose, chassis the body
   the wheels hang on (null: the ground, fixed in the world) and chassis_com its centre of mass in
   the vehicle frame. Names of bodies and elements start with the track's name ("left.shoe_07"). */
td_status track_build(struct td_world *world, const td_track_spec *spec, td_pose frame, td_body_id chassis,
                      td_vec3 chassis_com, td_track_ids *ids, td_error *err);
void track_ids_free(td_track_ids *ids);

#endif
