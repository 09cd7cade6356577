/* src/mb/fault.c: runaway penetration of body contacts (fault.h; docs/faults.md).
 *
 * The check runs once per world step over the contacts the step left (tens to hundreds: a track's
 * shoes on the ground, its wheels on the shoes), comparing each point's depth, already computed
 * by collide, with a bound fixed at finalize. It reads and writes no state of the run, so it
 * cannot change a result; its cost is one compare per contact point against the collision query
 * that made it.
 */
#include "fault.h"

#include <math.h>
#include <stdio.h>

#include "shape.h"

void fault_prepare(td_world *w)
{
    td_free(w->shape_thickness);
    w->shape_thickness = td_alloc((size_t)(w->shape_count > 0 ? w->shape_count : 1) * sizeof *w->shape_thickness);
    for (int i = 0; i < w->shape_count; ++i) {
        const td_shape *s = &w->shapes[i];
        w->shape_thickness[i] = INFINITY;
        if (s->geom.kind == TD_SHAPE_HALFSPACE || s->geom.kind == TD_SHAPE_MESH) continue;
        const td_mesh *mesh = NULL;
        td_vec3 lo, hi;
        /* the extents at the identity pose: 2r for a sphere or capsule, min(2r, length) for a
           cylinder, the smallest side of a box, of a convex hull's box */
        const td_pose local = pose_identity();
        td_shape_ops_table[s->geom.kind].aabb(&s->geom, s->points, mesh, &local, &lo, &hi);
        double t = fmin(hi.x - lo.x, fmin(hi.y - lo.y, hi.z - lo.z));
        if (t > 0.0 && isfinite(t)) w->shape_thickness[i] = t;
    }
}

/* "body 'shoe_3' (shape 0, box 30 mm thick)" */
static void shape_label(const td_world *w, int i, char *out, size_t size)
{
    const td_shape *sh = &w->shapes[i];
    int on_body = 0;
    for (int j = 0; j < i; ++j) on_body += w->shapes[j].body == sh->body;
    if (isfinite(w->shape_thickness[i]))
        snprintf(out, size, "body '%s' (shape %d, %s %.3g mm thick)", w->bodies[sh->body].name, on_body,
                 td_shape_ops_table[sh->geom.kind].name, w->shape_thickness[i] * 1e3);
    else
        snprintf(out, size, "body '%s' (shape %d, %s)", w->bodies[sh->body].name, on_body,
                 td_shape_ops_table[sh->geom.kind].name);
}

td_status fault_check_contacts(const td_world *w, td_error *err)
{
    for (int i = 0; i < w->contact_count; ++i) {
        const td_contact_point *p = &w->contacts[i].geo;
        double bound = TD_FAULT_DEPTH_SHARE * fmin(w->shape_thickness[p->shape_a], w->shape_thickness[p->shape_b]);
        if (!(p->depth > bound)) continue;  /* a NaN depth is the bodies' NaN, named by body_check */
        char a[320], b[320];
        shape_label(w, p->shape_a, a, sizeof a);
        shape_label(w, p->shape_b, b, sizeof b);
        return td_error_set(err, TD_ERR_RUNTIME,
                            "runaway penetration at t = %.6g s: %s and %s overlap by %.3g mm at (%.4g, %.4g, %.4g) m, "
                            "more than %.0f %% of the thinner shape's thickness (bound %.3g mm): the contact law no "
                            "longer holds them apart; check its stiffness against the load, the masses and the "
                            "initial overlaps",
                            world_contacts_time(w), a, b, p->depth * 1e3, p->point.x, p->point.y, p->point.z,
                            100.0 * TD_FAULT_DEPTH_SHARE, bound * 1e3);
    }
    return TD_OK;
}
