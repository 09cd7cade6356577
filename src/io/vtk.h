/* src/io/vtk.h: ParaView output (SPEC 2.7): VTU files of particles and of body meshes, and a .pvd
 * collection that puts them on a time axis.
 *
 * Particles are points (one VTK_VERTEX cell each) with point data radius (m), velocity (m/s),
 * force (N) and, when given, angular_velocity (rad/s), tag and material. Meshes are triangles
 * (VTK_TRIANGLE) placed at their poses, with cell data "body" (the body's index) so that a filter
 * can pick one body.
 *
 * Encoding: TD_VTK_RAW (the default for runs) is VTK XML "appended" data with encoding="raw" and
 * header_type="UInt64": the arrays follow the XML as little-endian binary blocks, each after its
 * 8-byte length, about 3x smaller than ASCII and exact (doubles are not printed and re-read).
 * TD_VTK_ASCII prints every value with 17 significant digits (readable in tests and diffs).
 * Files are written to NAME.tmp and renamed, so a killed run never leaves half a VTU.
 */
#ifndef TD_VTK_H
#define TD_VTK_H

#include <stdint.h>

#include "core/core.h"
#include "mb/mesh.h"
#include "quat.h"

typedef enum td_vtk_encoding {
    TD_VTK_RAW = 0,  /* appended raw binary */
    TD_VTK_ASCII,    /* inline ASCII */
} td_vtk_encoding;

/* A vector per item, wherever it is stored: component c of item i is comp[c][i * stride].
   Structure of arrays: three arrays and stride 1; an array of td_vec3: stride 3. comp[0] NULL:
   the field is absent. */
typedef struct td_vtk_vec {
    const double *comp[3];
    int stride;
} td_vtk_vec;

static inline td_vtk_vec vtk_vec_soa(const double *x, const double *y, const double *z)
{
    td_vtk_vec v = {{x, y, z}, 1};
    return v;
}
static inline td_vtk_vec vtk_vec_aos(const td_vec3 *a)
{
    td_vtk_vec v = {{a ? &a[0].x : NULL, a ? &a[0].y : NULL, a ? &a[0].z : NULL}, 3};
    return v;
}

typedef struct td_vtk_particles {
    int count;
    td_vtk_vec position;          /* m      required */
    const double *radius;         /* m      required */
    td_vtk_vec velocity;          /* m/s    optional */
    td_vtk_vec force;             /* N      optional */
    td_vtk_vec angular_velocity;  /* rad/s  optional */
    const int32_t *tag;           /* identity, optional */
    const int32_t *material;      /* material index, optional */
} td_vtk_particles;

/* Writes one VTU of particles. */
td_status vtk_write_particles(const char *path, const td_vtk_particles *p, td_vtk_encoding enc, td_error *err);

struct td_particles;
/* Writes the particles of a DEM system (particles.h): positions, radius, velocity, contact force
   of the last step, angular velocity, tag and material, in the system's current order. */
td_status vtk_write_dem(const char *path, const struct td_particles *ps, td_vtk_encoding enc, td_error *err);

/* One mesh placed in the world: a vertex v of the mesh is drawn at pose_apply(pose, v). For a
   body's mesh shape the pose is body pose * shape local pose. */
typedef struct td_vtk_mesh_part {
    const td_mesh *mesh;
    td_pose pose;
    int32_t body;                 /* written as cell data "body" */
} td_vtk_mesh_part;

/* Writes one VTU holding every part's triangles. */
td_status vtk_write_meshes(const char *path, const td_vtk_mesh_part *parts, int part_count, td_vtk_encoding enc,
                           td_error *err);

/* A ParaView collection (.pvd). Every add rewrites the whole file (tmp + rename), so it always
   lists exactly the snapshots written so far. part numbers datasets of the same time (e.g.
   0 = particles, 1 = bodies). */
typedef struct td_pvd td_pvd;
td_pvd *vtk_pvd_open(const char *path, td_error *err);
/* file is stored as given: make it relative to the .pvd's directory. */
td_status vtk_pvd_add(td_pvd *pvd, double time, int part, const char *file, td_error *err);
void vtk_pvd_close(td_pvd *pvd);

#endif
