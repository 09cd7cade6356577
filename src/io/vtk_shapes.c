/* src/io/vtk_shapes.c: tessellated shape surfaces for VTK snapshots. Drawing only: nothing in
 * the physics uses these triangles. */
#include "vtk_shapes.h"

#include <math.h>
#include <string.h>

#include "core/core.h"

static void surface_alloc(td_mesh *m, int nv, int nt)
{
    m->vertex_count = nv;
    m->vertices = td_calloc((size_t)nv, sizeof *m->vertices);
    m->triangle_count = nt;
    m->triangles = td_calloc((size_t)nt * 3, sizeof *m->triangles);
}

static void tri(td_mesh *m, int *k, int a, int b, int c)
{
    m->triangles[3 * *k] = a;
    m->triangles[3 * *k + 1] = b;
    m->triangles[3 * *k + 2] = c;
    (*k)++;
}

static void box_surface(td_vec3 lo, td_vec3 hi, td_mesh *m)
{
    surface_alloc(m, 8, 12);
    for (int i = 0; i < 8; ++i)
        m->vertices[i] = v3(i & 1 ? hi.x : lo.x, i & 2 ? hi.y : lo.y, i & 4 ? hi.z : lo.z);
    static const int f[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
    int k = 0;
    for (int i = 0; i < 6; ++i) {
        tri(m, &k, f[i][0], f[i][1], f[i][2]);
        tri(m, &k, f[i][0], f[i][2], f[i][3]);
    }
}

/* prism of n sides, radius r, from z = -h to +h, caps fanned around their centres */
static void cylinder_surface(double r, double h, td_mesh *m)
{
    enum { N = 24 };
    surface_alloc(m, 2 * N + 2, 4 * N);
    for (int i = 0; i < N; ++i) {
        double a = 2.0 * TD_PI * i / N;
        m->vertices[i] = v3(r * cos(a), r * sin(a), -h);
        m->vertices[N + i] = v3(r * cos(a), r * sin(a), h);
    }
    m->vertices[2 * N] = v3(0, 0, -h);
    m->vertices[2 * N + 1] = v3(0, 0, h);
    int k = 0;
    for (int i = 0; i < N; ++i) {
        int j = (i + 1) % N;
        tri(m, &k, i, j, N + j);
        tri(m, &k, i, N + j, N + i);
        tri(m, &k, 2 * N, j, i);
        tri(m, &k, 2 * N + 1, N + i, N + j);
    }
}

static void sphere_surface(double r, td_mesh *m)
{
    enum { NU = 12, NV = 8 };
    surface_alloc(m, NU * (NV - 1) + 2, 2 * NU * (NV - 1));
    for (int j = 1; j < NV; ++j) {
        double th = TD_PI * j / NV;
        for (int i = 0; i < NU; ++i) {
            double ph = 2.0 * TD_PI * i / NU;
            m->vertices[(j - 1) * NU + i] = v3(r * sin(th) * cos(ph), r * sin(th) * sin(ph), r * cos(th));
        }
    }
    int top = NU * (NV - 1), bottom = top + 1;
    m->vertices[top] = v3(0, 0, r);
    m->vertices[bottom] = v3(0, 0, -r);
    int k = 0;
    for (int i = 0; i < NU; ++i) {
        int n = (i + 1) % NU;
        tri(m, &k, top, i, n);
        tri(m, &k, bottom, (NV - 2) * NU + n, (NV - 2) * NU + i);
        for (int j = 0; j < NV - 2; ++j) {
            tri(m, &k, j * NU + i, (j + 1) * NU + i, (j + 1) * NU + n);
            tri(m, &k, j * NU + i, (j + 1) * NU + n, j * NU + n);
        }
    }
}

bool vtk_shape_surface(const td_shape_spec *s, const td_vec3 *points, const td_mesh *mesh, td_mesh *out)
{
    memset(out, 0, sizeof *out);
    switch (s->kind) {
    case TD_SHAPE_SPHERE: sphere_surface(s->u.sphere.radius, out); return true;
    case TD_SHAPE_BOX: box_surface(v3_neg(s->u.box.half), s->u.box.half, out); return true;
    case TD_SHAPE_CYLINDER: cylinder_surface(s->u.cylinder.radius, s->u.cylinder.half_length, out); return true;
    case TD_SHAPE_CAPSULE:
        cylinder_surface(s->u.capsule.radius, s->u.capsule.half_length + s->u.capsule.radius, out);
        return true;
    case TD_SHAPE_CONVEX: {
        if (!points || s->u.convex.count <= 0) return false;
        td_vec3 lo = points[0], hi = points[0];
        for (int i = 1; i < s->u.convex.count; ++i) lo = v3_min(lo, points[i]), hi = v3_max(hi, points[i]);
        box_surface(lo, hi, out);
        return true;
    }
    case TD_SHAPE_MESH:
        if (!mesh) return false;
        surface_alloc(out, mesh->vertex_count, mesh->triangle_count);
        memcpy(out->vertices, mesh->vertices, (size_t)mesh->vertex_count * sizeof *out->vertices);
        memcpy(out->triangles, mesh->triangles, (size_t)mesh->triangle_count * 3 * sizeof *out->triangles);
        return true;
    default: return false;
    }
}
