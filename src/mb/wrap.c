/* src/mb/wrap.c: the wrapped-path geometry of a track system (SPEC 2.5), pure functions.
 *
 * The wrapped path (wrap.h's header says which plane and which way round): the belt around the
 * wheels is the convex hull of their pitch circles. For n <= TD_WRAP_MAX circles an O(n^3) search
 * is both the simplest and plenty fast (it runs at build time only): an outer tangent from circle i
 * to circle j is a hull edge when every circle lies on its inner side. Road wheels of one radius at
 * one height all touch the same line; there the nearest valid j is taken, so the belt runs over
 * every one of them (zero wrap angle) instead of skipping them.
 *
 * The shoes are rigid links, so around a wheel they lie along chords, not along the arc: a chain of
 * N links of pitch p covers more path than N*p on the arcs (the polygon effect). The chain walk
 * below places pins at exact chord distance p on the path, and the tensioner travel is solved so
 * that the walked chain closes on itself; that is what makes a built track start at the bushing
 * length it was specified with, and so at the pretension it was specified with.
 */
#include "wrap.h"

#include <math.h>
#include <stdio.h>

/* Tolerances of the hull search: relative to the size of the wheel set, so a millimetre-scale model
   and a metre-scale one are treated alike. */
#define WRAP_REL_TOL 1e-9
#define WRAP_ANGLE_TOL 1e-9

static const char *circle_name(const char *const *names, int i, char *buf, size_t size)
{
    if (names && names[i] && names[i][0]) return names[i];
    snprintf(buf, size, "wheel %d", i + 1);
    return buf;
}

static double wrap_angle_0_2pi(double a)
{
    double w = fmod(a, 2.0 * TD_PI);
    if (w < 0.0) w += 2.0 * TD_PI;
    return w;
}

/* The outer tangent from circle a to circle b with both on its left (travel a -> b): outward
   normal (nx, nz), so that n.c_a + r_a == n.c_b + r_b. Needs |c_b - c_a| > |r_a - r_b|. */
static void outer_tangent(td_circle a, td_circle b, double *nx, double *nz)
{
    double dx = b.x - a.x, dz = b.z - a.z;
    double d = sqrt(dx * dx + dz * dz);
    double ex = dx / d, ez = dz / d;
    double ca = (a.r - b.r) / d;        /* n.e */
    double sa = sqrt(fmax(0.0, 1.0 - ca * ca));
    /* n = ca*e + sa*(e rotated by -90 degrees): to the right of the travel direction */
    *nx = ca * ex + sa * ez;
    *nz = ca * ez - sa * ex;
}

td_status wrap_path_build(const td_circle *circles, int n, const char *const *names, const char *ctx,
                          td_wrap_path *path, td_error *err)
{
    char b1[32], b2[32];
    const char *where = ctx ? ctx : "track";
    if (n < 2 || n > TD_WRAP_MAX)
        return td_error_set(err, TD_ERR_INPUT, "%s: a track needs 2 to %d wheels to wrap, got %d",
                            where, TD_WRAP_MAX, n);
    double scale = 0.0;
    for (int i = 0; i < n; ++i) {
        if (!(circles[i].r > 0.0) || !isfinite(circles[i].r) || !isfinite(circles[i].x) ||
            !isfinite(circles[i].z))
            return td_error_set(err, TD_ERR_INPUT,
                                "%s: %s: expected a positive pitch radius and a finite centre, got "
                                "r = %g m at (%g, %g) m",
                                where, circle_name(names, i, b1, sizeof b1), circles[i].r,
                                circles[i].x, circles[i].z);
        scale = fmax(scale, fabs(circles[i].x) + fabs(circles[i].z) + circles[i].r);
    }
    double tol = WRAP_REL_TOL * scale;

    /* 1. No two wheels may overlap: the belt cannot pass between them and the wheels would collide. */
    for (int i = 0; i < n; ++i)
        for (int j = i + 1; j < n; ++j) {
            double d = hypot(circles[j].x - circles[i].x, circles[j].z - circles[i].z);
            double gap = d - circles[i].r - circles[j].r;
            if (gap < -tol && d + fmin(circles[i].r, circles[j].r) <= fmax(circles[i].r, circles[j].r)) {
                int in = circles[i].r < circles[j].r ? i : j, out = in == i ? j : i;
                return td_error_set(err, TD_ERR_INPUT,
                                    "%s: %s lies inside %s (centres %.4f m apart, pitch radii %.4f and "
                                    "%.4f m); a wheel needs its own place on the frame",
                                    where, circle_name(names, in, b1, sizeof b1),
                                    circle_name(names, out, b2, sizeof b2), d, circles[in].r, circles[out].r);
            }
            if (gap < -tol)
                return td_error_set(err, TD_ERR_INPUT,
                                    "%s: %s and %s overlap by %.1f mm (centres %.4f m apart, pitch "
                                    "radii %.4f + %.4f m); move them apart or make them smaller",
                                    where, circle_name(names, i, b1, sizeof b1),
                                    circle_name(names, j, b2, sizeof b2), -gap * 1e3, d,
                                    circles[i].r, circles[j].r);
        }

    /* 2. For every circle, its outgoing hull edge: the outer tangent with all circles on the inside,
       the nearest one when several circles touch the same line. */
    int next[TD_WRAP_MAX];
    double next_nx[TD_WRAP_MAX], next_nz[TD_WRAP_MAX];
    for (int i = 0; i < n; ++i) {
        next[i] = -1;
        double best = INFINITY;
        for (int j = 0; j < n; ++j) {
            if (j == i) continue;
            double nx, nz;
            outer_tangent(circles[i], circles[j], &nx, &nz);
            double h = nx * circles[i].x + nz * circles[i].z + circles[i].r;
            int ok = 1;
            for (int k = 0; k < n && ok; ++k)
                if (nx * circles[k].x + nz * circles[k].z + circles[k].r > h + tol) ok = 0;
            if (!ok) continue;
            /* tangent length: along the travel direction t = n rotated by +90 degrees */
            double len = (circles[j].x - circles[i].x) * (-nz) + (circles[j].z - circles[i].z) * nx;
            if (len < best) { best = len; next[i] = j; next_nx[i] = nx; next_nz[i] = nz; }
        }
    }

    /* 3. Follow the edges from the first caller circle that has one, back to it. */
    int start = -1;
    for (int i = 0; i < n && start < 0; ++i)
        if (next[i] >= 0) start = i;
    path->count = 0;
    for (int i = 0; i < TD_WRAP_MAX; ++i) path->on_path[i] = -1;
    int cur = start;
    while (cur >= 0 && path->count <= n) {
        if (path->on_path[cur] >= 0) break;
        path->on_path[cur] = path->count;
        path->index[path->count++] = cur;
        cur = next[cur];
    }
    if (start < 0 || cur != start || path->count < 2)
        return td_error_set(err, TD_ERR_INPUT,
                            "%s: the wheels do not form a closed belt path (degenerate layout)", where);

    /* 4. Arcs and straights, in hull order. The edge leaving hull circle k has normal next_n[k]; the
       path arrives on circle k with the normal of the edge leaving circle k-1. */
    int m = path->count;
    double s = 0.0;
    for (int k = 0; k < m; ++k) {
        int i = path->index[k];
        int prev = path->index[(k + m - 1) % m];
        int j = path->index[(k + 1) % m];
        path->c[k] = circles[i];
        double a_in = atan2(next_nz[prev], next_nx[prev]);
        double a_out = atan2(next_nz[i], next_nx[i]);
        double w = wrap_angle_0_2pi(a_out - a_in);
        if (w > 2.0 * TD_PI - WRAP_ANGLE_TOL) w = 0.0;  /* collinear wheels: rounding, not a full turn */
        path->angle_in[k] = a_in;
        path->wrap[k] = w;
        double px = circles[i].x + circles[i].r * next_nx[i], pz = circles[i].z + circles[i].r * next_nz[i];
        double qx = circles[j].x + circles[j].r * next_nx[i], qz = circles[j].z + circles[j].r * next_nz[i];
        path->span[k] = hypot(qx - px, qz - pz);
        path->s_arc[k] = s;
        s += circles[i].r * w + path->span[k];
    }
    path->length = s;
    return TD_OK;
}

td_wrap_point wrap_path_point(const td_wrap_path *path, double s)
{
    double u = fmod(s, path->length);
    if (u < 0.0) u += path->length;
    int k = path->count - 1;
    for (int i = 1; i < path->count; ++i)
        if (u < path->s_arc[i]) { k = i - 1; break; }
    const td_circle *c = &path->c[k];
    double along = u - path->s_arc[k];
    double arc = c->r * path->wrap[k];
    td_wrap_point p;
    if (along <= arc) {
        double th = path->angle_in[k] + along / c->r;
        p.x = c->x + c->r * cos(th);
        p.z = c->z + c->r * sin(th);
        p.angle = th + 0.5 * TD_PI;
    } else {
        double th = path->angle_in[k] + path->wrap[k];
        double t = along - arc;
        p.angle = th + 0.5 * TD_PI;
        p.x = c->x + c->r * cos(th) + t * cos(p.angle);
        p.z = c->z + c->r * sin(th) + t * sin(p.angle);
    }
    return p;
}

/* Distance from (x, z) to the path point at s. */
static double chord_to(const td_wrap_path *path, double x, double z, double s)
{
    td_wrap_point p = wrap_path_point(path, s);
    return hypot(p.x - x, p.z - z);
}

/* The first path coordinate ahead of s whose point is at straight distance len from the point at
   s. A chord is never longer than its arc, so it is at least len ahead; the distance from a point
   of a convex curve grows along it up to the far side, so the first crossing is bracketed by
   stepping ahead in half lengths and then found by bisection. */
static double chord_ahead(const td_wrap_path *path, double s, double len)
{
    td_wrap_point a = wrap_path_point(path, s);
    double lo = s + len, hi = lo;
    while (chord_to(path, a.x, a.z, hi) < len && hi - s < 0.5 * path->length) { lo = hi; hi += 0.5 * len; }
    for (int it = 0; it < 200 && hi - lo > 1e-13 * (1.0 + fabs(hi)); ++it) {
        double mid = 0.5 * (lo + hi);
        if (chord_to(path, a.x, a.z, mid) < len) lo = mid; else hi = mid;
    }
    return 0.5 * (lo + hi);
}

void wrap_chain_walk(const td_wrap_path *path, int link_count, double pitch, double s0, double *s_pin)
{
    s_pin[0] = s0;
    for (int k = 0; k < link_count; ++k) s_pin[k + 1] = chord_ahead(path, s_pin[k], pitch);
}

void wrap_belt_walk(const td_wrap_path *path, int link_count, double pitch, double gap, double s0,
                    double *s_back, double *s_front)
{
    s_back[0] = s0;
    for (int k = 0; k < link_count; ++k) {
        s_front[k] = chord_ahead(path, s_back[k], pitch);
        s_back[k + 1] = gap > 0.0 ? chord_ahead(path, s_front[k], gap) : s_front[k];
    }
}

double wrap_belt_mismatch(const td_wrap_path *path, int link_count, double pitch, double gap, double s0)
{
    /* walked in blocks so that no allocation is needed for long chains */
    double s = s0;
    double back[65], front[64];
    int left = link_count;
    while (left > 0) {
        int now = left < 64 ? left : 64;
        wrap_belt_walk(path, now, pitch, gap, s, back, front);
        s = back[now];
        left -= now;
    }
    return s - (s0 + path->length);
}

double wrap_chain_mismatch(const td_wrap_path *path, int link_count, double pitch, double s0)
{
    return wrap_belt_mismatch(path, link_count, pitch, 0.0, s0);
}

td_wrap_point wrap_chain_link(const td_wrap_path *path, const double *s_pin, int k)
{
    td_wrap_point a = wrap_path_point(path, s_pin[k]);
    td_wrap_point b = wrap_path_point(path, s_pin[k + 1]);
    td_wrap_point p = {0.5 * (a.x + b.x), 0.5 * (a.z + b.z), atan2(b.z - a.z, b.x - a.x)};
    return p;
}

void wrap_path_strand_pull(const td_wrap_path *path, int k, double *fx, double *fz)
{
    double t_in = path->angle_in[k] + 0.5 * TD_PI;
    double t_out = t_in + path->wrap[k];
    *fx = cos(t_out) - cos(t_in);
    *fz = sin(t_out) - sin(t_in);
}

/* The chain's mismatch with circle `moving` displaced by travel along dir. */
static td_status mismatch_at(const td_circle *circles, int n, const char *const *names, const char *ctx,
                             int moving, double dir_x, double dir_z, double travel, int link_count,
                             double pitch, double gap, td_wrap_path *path, double *g, td_error *err)
{
    td_circle moved[TD_WRAP_MAX];
    for (int i = 0; i < n && i < TD_WRAP_MAX; ++i) moved[i] = circles[i];
    moved[moving].x += travel * dir_x;
    moved[moving].z += travel * dir_z;
    td_status st = wrap_path_build(moved, n, names, ctx, path, err);
    if (st != TD_OK) return st;
    *g = wrap_belt_mismatch(path, link_count, pitch, gap, 0.0);
    return TD_OK;
}

td_status wrap_tension_travel(const td_circle *circles, int n, const char *const *names, const char *ctx,
                              int moving, double dir_x, double dir_z, double travel_min,
                              double travel_max, int link_count, double pitch, double *travel,
                              td_wrap_path *path, td_error *err)
{
    return wrap_belt_travel(circles, n, names, ctx, moving, dir_x, dir_z, travel_min, travel_max, link_count,
                            pitch, 0.0, travel, path, err);
}

td_status wrap_belt_travel(const td_circle *circles, int n, const char *const *names, const char *ctx,
                           int moving, double dir_x, double dir_z, double travel_min, double travel_max,
                           int link_count, double pitch, double gap, double *travel, td_wrap_path *path,
                           td_error *err)
{
    const char *where = ctx ? ctx : "track";
    char b1[32];
    if (moving < 0 || moving >= n)
        return td_error_set(err, TD_ERR_INPUT, "%s: the tensioned wheel is not one of the %d wheels",
                            where, n);
    if (link_count < 3 || !(pitch > 0.0) || !(gap >= 0.0))
        return td_error_set(err, TD_ERR_INPUT,
                            "%s: expected at least 3 shoes of positive pitch, got %d of %g m", where,
                            link_count, pitch);
    double dl = hypot(dir_x, dir_z);
    if (!(dl > 0.0) || !(travel_max >= travel_min))
        return td_error_set(err, TD_ERR_INPUT,
                            "%s: the tensioner needs a slide direction and travel_min <= travel_max",
                            where);
    dir_x /= dl;
    dir_z /= dl;
    double link = pitch + gap, chain = link_count * link;
    td_wrap_path p_lo, p_hi;
    double g_lo, g_hi;
    td_status st = mismatch_at(circles, n, names, ctx, moving, dir_x, dir_z, travel_min, link_count,
                               pitch, gap, &p_lo, &g_lo, err);
    if (st != TD_OK) return st;
    st = mismatch_at(circles, n, names, ctx, moving, dir_x, dir_z, travel_max, link_count, pitch,
                     gap, &p_hi, &g_hi, err);
    if (st != TD_OK) return st;
    const char *wheel = circle_name(names, moving, b1, sizeof b1);
    if (g_lo < 0.0 && g_hi < 0.0) {
        int shorter = -g_lo < -g_hi ? 0 : 1;
        double missing = shorter == 0 ? -g_lo : -g_hi;
        return td_error_set(err, TD_ERR_INPUT,
                            "%s: track too short to wrap: %d shoes at a link of %.4f m (%.4f m of chain) "
                            "miss %.1f mm of the belt path (%.4f m with %s at its travel %.4f m); add "
                            "shoes or move the wheels closer together",
                            where, link_count, link, chain, missing * 1e3,
                            shorter == 0 ? p_lo.length : p_hi.length, wheel,
                            shorter == 0 ? travel_min : travel_max);
    }
    if (g_lo > 0.0 && g_hi > 0.0) {
        int tighter = g_lo < g_hi ? 0 : 1;
        double extra = tighter == 0 ? g_lo : g_hi;
        return td_error_set(err, TD_ERR_INPUT,
                            "%s: track too long for the tensioner: %d shoes at a link of %.4f m (%.4f m "
                            "of chain) leave %.1f mm of slack with %s at its travel %.4f m (path "
                            "%.4f m); remove shoes or lengthen the tensioner travel",
                            where, link_count, link, chain, extra * 1e3, wheel,
                            tighter == 0 ? travel_min : travel_max,
                            tighter == 0 ? p_lo.length : p_hi.length);
    }
    /* 5. Bisection on the travel: the mismatch changes sign in [travel_min, travel_max]. */
    double lo = travel_min, hi = travel_max, glo = g_lo;
    double mid = 0.5 * (lo + hi), g = 0.0;
    if (g_lo == 0.0) { mid = lo; hi = lo; }
    else if (g_hi == 0.0) { mid = hi; lo = hi; }
    for (int it = 0; it < 200 && hi - lo > 1e-12 * (1.0 + fabs(hi)); ++it) {
        mid = 0.5 * (lo + hi);
        st = mismatch_at(circles, n, names, ctx, moving, dir_x, dir_z, mid, link_count, pitch, gap, path,
                         &g, err);
        if (st != TD_OK) return st;
        if ((g < 0.0) == (glo < 0.0)) { lo = mid; glo = g; } else hi = mid;
    }
    *travel = 0.5 * (lo + hi);
    return mismatch_at(circles, n, names, ctx, moving, dir_x, dir_z, *travel, link_count, pitch, gap, path,
                       &g, err);
}

td_quat wrap_orientation(double angle)
{
    return quat_from_axis_angle(v3(0.0, 1.0, 0.0), -angle);
}

