/* src/mb/shape.c: the shape ops table (STYLE 4) and the specs' defaults.
 *
 * One row per td_shape_kind: a new shape kind is an enum value, one row here and rows in
 * collide.c's pair table. Mass properties are closed forms for the primitives; convex hulls and
 * meshes integrate over their surface by the divergence theorem (shape_polyhedron_moments), so a
 * mesh box and a box primitive of the same size agree to rounding.
 */
#include "shape.h"

#include <math.h>

#include "fcl_bridge.h"
#include "hull.h"

td_shape_spec td_shape_spec_default(td_shape_kind kind)
{
    td_shape_spec s = {0};
    s.kind = kind;
    s.local = pose_identity();
    s.material = 0;
    s.category = 1u;          /* Box2D's default category */
    s.mask = 0xffffffffu;     /* touches every category */
    if (kind == TD_SHAPE_HALFSPACE) s.u.halfspace.normal = v3(0.0, 0.0, 1.0);  /* a floor at z = 0 */
    return s;
}

/* ---- helpers -------------------------------------------------------------------------------- */

static void mass_none(double *mass, td_vec3 *com, td_mat3 *inertia)
{
    *mass = 0.0;
    *com = v3_zero();
    *inertia = m3_zero();
}

/* Inertia about the centre from the second moment C (per unit density): I = tr(C) 1 - C. */
static td_mat3 inertia_from_second_moment(td_mat3 C, double density)
{
    double tr = C.m[0][0] + C.m[1][1] + C.m[2][2];
    td_mat3 I;
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) I.m[i][j] = density * ((i == j ? tr : 0.0) - C.m[i][j]);
    return I;
}

double shape_polyhedron_moments(const td_vec3 *v, const int32_t *tri, int triangle_count, td_vec3 *centroid,
                                td_mat3 *second_moment)
{
    /* integrate relative to the first vertex: the tetrahedra are then small and the sums do not
       cancel large terms for a mesh far from its origin */
    td_vec3 r0 = triangle_count > 0 ? v[tri[0]] : v3_zero();
    double vol = 0.0;
    td_vec3 first = v3_zero();
    td_mat3 C = m3_zero();
    for (int t = 0; t < triangle_count; ++t) {
        td_vec3 a = v3_sub(v[tri[3 * t]], r0), b = v3_sub(v[tri[3 * t + 1]], r0), c = v3_sub(v[tri[3 * t + 2]], r0);
        double det = v3_dot(a, v3_cross(b, c));  /* 6 x signed volume of the tetrahedron (0, a, b, c) */
        td_vec3 s = v3_add(v3_add(a, b), c);
        vol += det / 6.0;
        first = v3_madd(first, s, det / 24.0);   /* volume x centroid (s/4) */
        /* canonical tetrahedron covariance (Blow & Binstock): det/120 (sum v v^T + s s^T) */
        for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j)
                C.m[i][j] += det / 120.0 *
                             (v3_comp(a, i) * v3_comp(a, j) + v3_comp(b, i) * v3_comp(b, j) +
                              v3_comp(c, i) * v3_comp(c, j) + v3_comp(s, i) * v3_comp(s, j));
    }
    if (!(vol > 0.0)) {
        *centroid = v3_zero();
        *second_moment = m3_zero();
        return vol;
    }
    td_vec3 g = v3_scale(first, 1.0 / vol);
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) C.m[i][j] -= vol * v3_comp(g, i) * v3_comp(g, j);  /* parallel axes */
    *centroid = v3_add(g, r0);
    *second_moment = C;
    return vol;
}

static void mass_polyhedron(const td_vec3 *v, const int32_t *tri, int n, double density, double *mass, td_vec3 *com,
                            td_mat3 *inertia)
{
    td_mat3 C;
    double vol = shape_polyhedron_moments(v, tri, n, com, &C);
    if (!(vol > 0.0)) {
        mass_none(mass, com, inertia);
        return;
    }
    *mass = density * vol;
    *inertia = inertia_from_second_moment(C, density);
}

/* AABB of points under a pose. */
static void aabb_points(const td_vec3 *p, int n, const td_pose *world, td_vec3 *lo, td_vec3 *hi)
{
    *lo = v3(INFINITY, INFINITY, INFINITY);
    *hi = v3(-INFINITY, -INFINITY, -INFINITY);
    for (int i = 0; i < n; ++i) {
        td_vec3 w = pose_apply(*world, p[i]);
        *lo = v3_min(*lo, w);
        *hi = v3_max(*hi, w);
    }
}

static double bound_points(const td_vec3 *p, int n)
{
    double r2 = 0.0;
    for (int i = 0; i < n; ++i) r2 = td_fmax(r2, v3_len2(p[i]));
    return sqrt(r2);
}

/* AABB of a segment of half length h along the pose's z axis, swept by a sphere of radius r
   (capsule), or by a disc of radius r perpendicular to it (cylinder). */
static void aabb_axial(const td_pose *world, double r, double h, bool is_disc, td_vec3 *lo, td_vec3 *hi)
{
    td_vec3 a = quat_rotate(world->q, v3(0.0, 0.0, 1.0));
    double e[3];
    for (int i = 0; i < 3; ++i) {
        double ai = v3_comp(a, i);
        /* a disc of radius r with unit normal a reaches r*sqrt(1 - a_i^2) along axis i */
        e[i] = fabs(ai) * h + (is_disc ? r * sqrt(td_fmax(0.0, 1.0 - ai * ai)) : r);
    }
    td_vec3 ext = v3(e[0], e[1], e[2]);
    *lo = v3_sub(world->p, ext);
    *hi = v3_add(world->p, ext);
}

/* ---- sphere --------------------------------------------------------------------------------- */

static void sphere_aabb(const td_shape_spec *s, const td_vec3 *pt, const td_mesh *m, const td_pose *w, td_vec3 *lo,
                        td_vec3 *hi)
{
    (void)pt, (void)m;
    double r = s->u.sphere.radius;
    *lo = v3_sub(w->p, v3(r, r, r));
    *hi = v3_add(w->p, v3(r, r, r));
}

static void sphere_mass(const td_shape_spec *s, const td_vec3 *pt, const td_mesh *m, double rho, double *mass,
                        td_vec3 *com, td_mat3 *I)
{
    (void)pt, (void)m;
    double r = s->u.sphere.radius;
    *mass = rho * 4.0 / 3.0 * TD_PI * r * r * r;
    *com = v3_zero();
    double i = 0.4 * *mass * r * r;  /* 2/5 m r^2 */
    *I = m3_diag(v3(i, i, i));
}

static double sphere_bound(const td_shape_spec *s, const td_vec3 *pt, const td_mesh *m)
{
    (void)pt, (void)m;
    return s->u.sphere.radius;
}

static td_fcl_object *sphere_fcl(const td_shape_spec *s, const td_vec3 *pt, const td_mesh *m)
{
    (void)pt, (void)m;
    return fcl_bridge_sphere(s->u.sphere.radius);
}

/* ---- box ------------------------------------------------------------------------------------ */

static void box_aabb(const td_shape_spec *s, const td_vec3 *pt, const td_mesh *m, const td_pose *w, td_vec3 *lo, td_vec3 *hi)
{
    (void)pt, (void)m;
    td_mat3 R = quat_to_mat3(w->q);
    td_vec3 h = s->u.box.half, e;
    /* extent along world axis i: sum_j |R_ij| h_j */
    e.x = fabs(R.m[0][0]) * h.x + fabs(R.m[0][1]) * h.y + fabs(R.m[0][2]) * h.z;
    e.y = fabs(R.m[1][0]) * h.x + fabs(R.m[1][1]) * h.y + fabs(R.m[1][2]) * h.z;
    e.z = fabs(R.m[2][0]) * h.x + fabs(R.m[2][1]) * h.y + fabs(R.m[2][2]) * h.z;
    *lo = v3_sub(w->p, e);
    *hi = v3_add(w->p, e);
}

static void box_mass(const td_shape_spec *s, const td_vec3 *pt, const td_mesh *m, double rho, double *mass,
                     td_vec3 *com, td_mat3 *I)
{
    (void)pt, (void)m;
    td_vec3 h = s->u.box.half;
    *mass = rho * 8.0 * h.x * h.y * h.z;
    *com = v3_zero();
    /* m (b^2 + c^2) / 12 with full sides b = 2 h_y, c = 2 h_z */
    double k = *mass / 3.0;
    *I = m3_diag(v3(k * (h.y * h.y + h.z * h.z), k * (h.x * h.x + h.z * h.z), k * (h.x * h.x + h.y * h.y)));
}

static double box_bound(const td_shape_spec *s, const td_vec3 *pt, const td_mesh *m)
{
    (void)pt, (void)m;
    return v3_len(s->u.box.half);
}

static td_fcl_object *box_fcl(const td_shape_spec *s, const td_vec3 *pt, const td_mesh *m)
{
    (void)pt, (void)m;
    return fcl_bridge_box(s->u.box.half);
}

/* ---- cylinder ------------------------------------------------------------------------------- */

static void cylinder_aabb(const td_shape_spec *s, const td_vec3 *pt, const td_mesh *m, const td_pose *w, td_vec3 *lo,
                          td_vec3 *hi)
{
    (void)pt, (void)m;
    aabb_axial(w, s->u.cylinder.radius, s->u.cylinder.half_length, true, lo, hi);
}

static void cylinder_mass(const td_shape_spec *s, const td_vec3 *pt, const td_mesh *m, double rho, double *mass,
                          td_vec3 *com, td_mat3 *I)
{
    (void)pt, (void)m;
    double r = s->u.cylinder.radius, h = s->u.cylinder.half_length;
    *mass = rho * TD_PI * r * r * 2.0 * h;
    *com = v3_zero();
    /* axial m r^2 / 2; transverse m (3 r^2 + L^2) / 12 with L = 2h */
    double ia = 0.5 * *mass * r * r, it = *mass * (3.0 * r * r + 4.0 * h * h) / 12.0;
    *I = m3_diag(v3(it, it, ia));
}

static double cylinder_bound(const td_shape_spec *s, const td_vec3 *pt, const td_mesh *m)
{
    (void)pt, (void)m;
    return hypot(s->u.cylinder.radius, s->u.cylinder.half_length);
}

static td_fcl_object *cylinder_fcl(const td_shape_spec *s, const td_vec3 *pt, const td_mesh *m)
{
    (void)pt, (void)m;
    return fcl_bridge_cylinder(s->u.cylinder.radius, s->u.cylinder.half_length);
}

/* ---- capsule -------------------------------------------------------------------------------- */

static void capsule_aabb(const td_shape_spec *s, const td_vec3 *pt, const td_mesh *m, const td_pose *w, td_vec3 *lo,
                         td_vec3 *hi)
{
    (void)pt, (void)m;
    aabb_axial(w, s->u.capsule.radius, s->u.capsule.half_length, false, lo, hi);
}

static void capsule_mass(const td_shape_spec *s, const td_vec3 *pt, const td_mesh *m, double rho, double *mass,
                         td_vec3 *com, td_mat3 *I)
{
    (void)pt, (void)m;
    double r = s->u.capsule.radius, h = s->u.capsule.half_length;
    double mc = rho * TD_PI * r * r * 2.0 * h;         /* the cylinder part */
    double ms = rho * 4.0 / 3.0 * TD_PI * r * r * r;   /* the two hemispheres together */
    *mass = mc + ms;
    *com = v3_zero();
    double ia = 0.5 * mc * r * r + 0.4 * ms * r * r;
    /* each hemisphere: own centre 3r/8 beyond the segment end, I_own = (2/5 - 9/64) m r^2; parallel
       axes to the capsule's centre give ms (2 r^2 / 5 + h^2 + 3 h r / 4) for the pair */
    double it = mc * (3.0 * r * r + 4.0 * h * h) / 12.0 + ms * (0.4 * r * r + h * h + 0.75 * h * r);
    *I = m3_diag(v3(it, it, ia));
}

static double capsule_bound(const td_shape_spec *s, const td_vec3 *pt, const td_mesh *m)
{
    (void)pt, (void)m;
    return s->u.capsule.radius + s->u.capsule.half_length;
}

static td_fcl_object *capsule_fcl(const td_shape_spec *s, const td_vec3 *pt, const td_mesh *m)
{
    (void)pt, (void)m;
    return fcl_bridge_capsule(s->u.capsule.radius, s->u.capsule.half_length);
}

/* ---- convex hull ---------------------------------------------------------------------------- */

static void convex_aabb(const td_shape_spec *s, const td_vec3 *pt, const td_mesh *m, const td_pose *w, td_vec3 *lo,
                        td_vec3 *hi)
{
    (void)m;
    aabb_points(pt, s->u.convex.count, w, lo, hi);
}

static void convex_mass(const td_shape_spec *s, const td_vec3 *pt, const td_mesh *m, double rho, double *mass,
                        td_vec3 *com, td_mat3 *I)
{
    (void)m;
    int32_t *tri;
    int n = hull_build(pt, s->u.convex.count, &tri);
    mass_polyhedron(pt, tri, n, rho, mass, com, I);
    td_free(tri);
}

static double convex_bound(const td_shape_spec *s, const td_vec3 *pt, const td_mesh *m)
{
    (void)m;
    return bound_points(pt, s->u.convex.count);
}

static td_fcl_object *convex_fcl(const td_shape_spec *s, const td_vec3 *pt, const td_mesh *m)
{
    (void)m;
    int32_t *tri;
    int n = hull_build(pt, s->u.convex.count, &tri);
    if (n == 0) return NULL;
    /* FCL walks the hull's vertex neighbours to find support points, so it must get hull vertices
       only: renumber the used points */
    int count = s->u.convex.count;
    int32_t *map = td_alloc((size_t)count * sizeof *map);
    td_vec3 *hv = td_alloc((size_t)count * sizeof *hv);
    for (int i = 0; i < count; ++i) map[i] = -1;
    int used = 0;
    for (int k = 0; k < 3 * n; ++k) {
        if (map[tri[k]] < 0) {
            map[tri[k]] = used;
            hv[used++] = pt[tri[k]];
        }
        tri[k] = map[tri[k]];
    }
    td_fcl_object *o = fcl_bridge_convex(hv, used, tri, n);
    td_free(map);
    td_free(hv);
    td_free(tri);
    return o;
}

/* ---- half-space ----------------------------------------------------------------------------- */

static void halfspace_aabb(const td_shape_spec *s, const td_vec3 *pt, const td_mesh *m, const td_pose *w, td_vec3 *lo,
                           td_vec3 *hi)
{
    (void)pt, (void)m;
    *lo = v3(-INFINITY, -INFINITY, -INFINITY);
    *hi = v3(INFINITY, INFINITY, INFINITY);
    /* bounded on one side only when the world normal is a coordinate axis */
    td_vec3 n = quat_rotate(w->q, s->u.halfspace.normal);
    double off = s->u.halfspace.offset + v3_dot(n, w->p);
    double c[3] = {n.x, n.y, n.z};
    for (int i = 0; i < 3; ++i) {
        if (c[(i + 1) % 3] != 0.0 || c[(i + 2) % 3] != 0.0 || c[i] == 0.0) continue;
        /* n = +e_i: solid x_i <= off / n_i; n = -e_i: solid x_i >= off / n_i */
        double bound = off / c[i];
        if (c[i] > 0.0) *(&hi->x + i) = bound;
        else *(&lo->x + i) = bound;
    }
}

static void halfspace_mass(const td_shape_spec *s, const td_vec3 *pt, const td_mesh *m, double rho, double *mass,
                           td_vec3 *com, td_mat3 *I)
{
    (void)s, (void)pt, (void)m, (void)rho;
    mass_none(mass, com, I);  /* ground geometry: infinite, so it gives its body no mass */
}

static double halfspace_bound(const td_shape_spec *s, const td_vec3 *pt, const td_mesh *m)
{
    (void)s, (void)pt, (void)m;
    return INFINITY;
}

static td_fcl_object *halfspace_fcl(const td_shape_spec *s, const td_vec3 *pt, const td_mesh *m)
{
    (void)pt, (void)m;
    return fcl_bridge_halfspace(v3_normalize(s->u.halfspace.normal), s->u.halfspace.offset);
}

/* ---- mesh ----------------------------------------------------------------------------------- */

static void mesh_aabb(const td_shape_spec *s, const td_vec3 *pt, const td_mesh *m, const td_pose *w, td_vec3 *lo, td_vec3 *hi)
{
    (void)s, (void)pt;
    aabb_points(m->vertices, m->vertex_count, w, lo, hi);
}

static void mesh_mass(const td_shape_spec *s, const td_vec3 *pt, const td_mesh *m, double rho, double *mass,
                      td_vec3 *com, td_mat3 *I)
{
    (void)s, (void)pt;
    mass_polyhedron(m->vertices, m->triangles, m->triangle_count, rho, mass, com, I);
}

static double mesh_bound(const td_shape_spec *s, const td_vec3 *pt, const td_mesh *m)
{
    (void)s, (void)pt;
    return bound_points(m->vertices, m->vertex_count);
}

static td_fcl_object *mesh_fcl(const td_shape_spec *s, const td_vec3 *pt, const td_mesh *m)
{
    (void)s, (void)pt;
    return fcl_bridge_mesh(m->vertices, m->vertex_count, m->triangles, m->triangle_count);
}

/* ---- the table ------------------------------------------------------------------------------ */

const td_shape_ops td_shape_ops_table[] = {
    [TD_SHAPE_SPHERE] = {"sphere", sphere_aabb, sphere_mass, sphere_bound, sphere_fcl},
    [TD_SHAPE_BOX] = {"box", box_aabb, box_mass, box_bound, box_fcl},
    [TD_SHAPE_CYLINDER] = {"cylinder", cylinder_aabb, cylinder_mass, cylinder_bound, cylinder_fcl},
    [TD_SHAPE_CAPSULE] = {"capsule", capsule_aabb, capsule_mass, capsule_bound, capsule_fcl},
    [TD_SHAPE_CONVEX] = {"convex", convex_aabb, convex_mass, convex_bound, convex_fcl},
    [TD_SHAPE_HALFSPACE] = {"halfspace", halfspace_aabb, halfspace_mass, halfspace_bound, halfspace_fcl},
    [TD_SHAPE_MESH] = {"mesh", mesh_aabb, mesh_mass, mesh_bound, mesh_fcl},
};
_Static_assert(sizeof td_shape_ops_table / sizeof td_shape_ops_table[0] == TD_SHAPE_COUNT,
               "one shape ops row per td_shape_kind");

void shape_mass_properties(const td_shape_spec *s, const td_vec3 *points, const td_mesh *mesh, double density,
                           double *mass, td_vec3 *com_local, td_mat3 *inertia_about_com)
{
    td_shape_ops_table[s->kind].mass(s, points, mesh, density, mass, com_local, inertia_about_com);
}

void shape_aabb(const td_shape_spec *s, const td_vec3 *points, const td_mesh *mesh, const td_pose *world, td_vec3 *lo,
                td_vec3 *hi)
{
    td_shape_ops_table[s->kind].aabb(s, points, mesh, world, lo, hi);
}

double shape_bound_radius(const td_shape_spec *s, const td_vec3 *points, const td_mesh *mesh)
{
    return td_shape_ops_table[s->kind].bound_radius(s, points, mesh);
}

td_fcl_object *shape_fcl_make(const td_shape_spec *s, const td_vec3 *points, const td_mesh *mesh)
{
    return td_shape_ops_table[s->kind].fcl_make(s, points, mesh);
}
