/* src/mb/wrap.h: the wrapped path of a track system: belt around wheels, chain of shoes on it.
 *
 * Geometry lives in the track plane: the vehicle's x-z plane (x forward, z up), wheels as circles
 * of their pitch radius (the radius of the line the shoe pins run on: wheel radius + the pin's depth
 * below the shoe's inner face). The belt path is the convex hull of those circles: arcs on the
 * wheels joined by outer tangent segments, traversed counter-clockwise as seen with x to the right
 * and z up (from the vehicle's right side, looking along +y). A shoe's frame on the path: local x
 * along the travel direction, local z towards the wheels (the inner face, guide lugs), local y =
 * world y; on the bottom run that is the identity. Grousers point to local -z.
 *
 * Every function here is pure (reads its arguments, writes its outputs), so the geometry is tested
 * without a world (tests/test_track.c) and the builder (src/mb/track.c) only turns results into bodies.
 */
#ifndef TD_WRAP_H
#define TD_WRAP_H

#include "core/core.h"
#include "quat.h"

enum { TD_WRAP_MAX = 32 };  /* circles per track system (sprocket, idler, rollers): Chrono's M113 has 10 */

/* One wheel as the wrapped path sees it. */
typedef struct td_circle {
    double x;   /* m  centre, forward */
    double z;   /* m  centre, up */
    double r;   /* m  pitch radius (> 0) */
} td_circle;

/* The belt path around a set of circles: hull circles in travel order, arc k on circle k, then the
   straight from circle k to circle k+1 (cyclic). The path coordinate s starts where the path
   arrives on hull circle 0 and runs to length. */
typedef struct td_wrap_path {
    int count;                    /* circles on the path (hull), >= 2 */
    int index[TD_WRAP_MAX];       /* hull circle k -> index in the caller's circle array */
    td_circle c[TD_WRAP_MAX];     /* copies, hull order */
    double angle_in[TD_WRAP_MAX]; /* rad  direction (from +x towards +z) of the outward normal where
                                          the path arrives on circle k; the arc then turns ccw */
    double wrap[TD_WRAP_MAX];     /* rad  wrap angle on circle k, in [0, 2*pi) */
    double span[TD_WRAP_MAX];     /* m    straight from circle k to circle k+1 */
    double s_arc[TD_WRAP_MAX];    /* m    path coordinate where the arc on circle k starts */
    double length;                /* m    total path length */
    int on_path[TD_WRAP_MAX];     /* per caller circle: hull position k, or -1 when the belt misses it */
} td_wrap_path;

/* A point of the path: position and the travel direction. */
typedef struct td_wrap_point {
    double x, z;    /* m   */
    double angle;   /* rad direction of travel, from +x towards +z */
} td_wrap_point;

/* Builds the path around n circles (2 <= n <= TD_WRAP_MAX). names[i] label the circles in messages
   (may be NULL); ctx prefixes every message ("track 'left'"). Refuses (TD_ERR_INPUT) radii that are
   not positive, overlapping circles (saying by how much) and circles the belt cannot wrap. Circles
   inside the hull are kept out of the path (on_path = -1): the belt does not touch them. */
td_status wrap_path_build(const td_circle *circles, int n, const char *const *names, const char *ctx,
                          td_wrap_path *path, td_error *err);

/* The point at path coordinate s (any real s: taken modulo the length). */
td_wrap_point wrap_path_point(const td_wrap_path *path, double s);

/* A chain of link_count rigid links of length pitch laid along the path, pins on the path: pin 0 at
   s0, each next pin at the first point ahead whose straight distance from the previous pin is
   pitch (so links are chords across the arcs, the polygon effect of a real chain). s_pin receives
   link_count + 1 unwrapped coordinates (s_pin[link_count] is where the chain's last pin falls). */
void wrap_chain_walk(const td_wrap_path *path, int link_count, double pitch, double s0, double *s_pin);

/* A belt of link_count shoes whose pin markers lie on the path: shoe k is a chord of length pitch
   from its back marker s_back[k] to its front marker s_front[k], and the bushing after it a chord of
   length gap (its stretch, F_t / k) from s_front[k] to the next shoe's back marker s_back[k + 1].
   Every bushing then starts at the same stretch, also where the belt turns on a wheel (with both
   markers of a bushing on one pin, each half a stretch along its own shoe, a turn of dtheta between
   the shoes would shorten the stretch to gap cos(dtheta / 2)). s_back receives link_count + 1
   coordinates (s_back[link_count]: where the belt closes), s_front link_count; gap 0 is the chain
   walk above. */
void wrap_belt_walk(const td_wrap_path *path, int link_count, double pitch, double gap, double s0,
                    double *s_back, double *s_front);

/* s_back[N] - (s0 + length) of that belt, in m of path; zero: the belt closes. */
double wrap_belt_mismatch(const td_wrap_path *path, int link_count, double pitch, double gap, double s0);

/* How much the chain overshoots the path: s_pin[N] - (s0 + length), in m of path. Zero: the chain
   closes. Positive: the chain is longer than the path (slack to take up). Negative: too short. */
double wrap_chain_mismatch(const td_wrap_path *path, int link_count, double pitch, double s0);

/* Pose of link k of a walked chain in the track plane: the midpoint of its pins and the chord's
   direction (shoe local x along it). */
td_wrap_point wrap_chain_link(const td_wrap_path *path, const double *s_pin, int k);

/* The belt's pull on hull circle k per newton of belt tension (N/N): t_out - t_in, the two strand
   directions. The tensioner spring must push the idler with -F_t times this along its slide. */
void wrap_path_strand_pull(const td_wrap_path *path, int k, double *fx, double *fz);

/* Tensioner: moves circle `moving` along the unit direction (dir_x, dir_z) by a travel in
   [travel_min, travel_max] (m) until a chain of link_count links of length pitch closes on the path
   (mismatch zero, s0 = 0). On success *travel is the travel and *path the closed path. A chain too
   short to wrap even at travel_min, or too long to be taken up at travel_max, is bad input with a
   message saying how much length is missing or left over. */
td_status wrap_tension_travel(const td_circle *circles, int n, const char *const *names, const char *ctx,
                              int moving, double dir_x, double dir_z, double travel_min,
                              double travel_max, int link_count, double pitch, double *travel,
                              td_wrap_path *path, td_error *err);

/* The same for a belt of shoes of length pitch joined by bushings stretched by gap (wrap_belt_walk);
   the messages give the link as pitch + gap. wrap_tension_travel is gap 0. */
td_status wrap_belt_travel(const td_circle *circles, int n, const char *const *names, const char *ctx,
                           int moving, double dir_x, double dir_z, double travel_min, double travel_max,
                           int link_count, double pitch, double gap, double *travel, td_wrap_path *path,
                           td_error *err);

/* Rotation of a shoe whose travel direction in the track plane is angle (rad): about world y by
   -angle, so local x follows the path and local z points towards the wheels. */
td_quat wrap_orientation(double angle);

#endif
