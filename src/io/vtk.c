/* src/io/vtk.c: VTU and PVD writers (see vtk.h for the layout and the encodings).
 *
 * Every array of a piece is first packed into one contiguous buffer of its VTK type; then the
 * XML is written with each array's offset into the appended block (raw) or its values (ASCII).
 * Packing costs one copy per snapshot; it keeps the two encodings one code path, and snapshots
 * are rare next to steps.
 */
#include "vtk.h"

#include <errno.h>
#include <stdio.h>
#include <string.h>

#include "dem/particles.h"

typedef enum vtk_type { VTK_F64, VTK_I32, VTK_I64, VTK_U8 } vtk_type;
static const char *const vtk_type_names[] = {"Float64", "Int32", "Int64", "UInt8"};
static const size_t vtk_type_sizes[] = {8, 4, 8, 1};

typedef struct vtk_array {
    const char *name;
    vtk_type type;
    int components;
    int64_t count;          /* tuples */
    unsigned char *data;    /* count * components values of type */
} vtk_array;

static vtk_array vtk_array_new(const char *name, vtk_type type, int components, int64_t count)
{
    vtk_array a = {name, type, components, count, NULL};
    a.data = td_alloc((size_t)(count * components) * vtk_type_sizes[type]);
    return a;
}

static vtk_array vtk_array_vec(const char *name, td_vtk_vec v, int count)
{
    vtk_array a = vtk_array_new(name, VTK_F64, 3, count);
    double *d = (double *)a.data;
    for (int i = 0; i < count; ++i)
        for (int c = 0; c < 3; ++c) d[3 * i + c] = v.comp[c][(size_t)i * v.stride];
    return a;
}

static vtk_array vtk_array_copy(const char *name, vtk_type type, const void *src, int count)
{
    vtk_array a = vtk_array_new(name, type, 1, count);
    memcpy(a.data, src, (size_t)count * vtk_type_sizes[type]);
    return a;
}

static size_t vtk_array_bytes(const vtk_array *a)
{
    return (size_t)(a->count * a->components) * vtk_type_sizes[a->type];
}

/* The arrays of one piece, in the order they are written. */
typedef struct vtk_piece {
    int64_t points, cells;
    vtk_array point_data[8];
    int point_data_count;
    vtk_array cell_data[2];
    int cell_data_count;
    vtk_array points_xyz, connectivity, offsets, types;
} vtk_piece;

static void vtk_piece_free(vtk_piece *p)
{
    for (int i = 0; i < p->point_data_count; ++i) td_free(p->point_data[i].data);
    for (int i = 0; i < p->cell_data_count; ++i) td_free(p->cell_data[i].data);
    td_free(p->points_xyz.data);
    td_free(p->connectivity.data);
    td_free(p->offsets.data);
    td_free(p->types.data);
}

static void vtk_write_ascii_values(FILE *f, const vtk_array *a)
{
    int64_t n = a->count * a->components;
    for (int64_t i = 0; i < n; ++i) {
        switch (a->type) {
        case VTK_F64: fprintf(f, "%.17g", ((const double *)a->data)[i]); break;
        case VTK_I32: fprintf(f, "%d", (int)((const int32_t *)a->data)[i]); break;
        case VTK_I64: fprintf(f, "%lld", (long long)((const int64_t *)a->data)[i]); break;
        case VTK_U8: fprintf(f, "%u", (unsigned)a->data[i]); break;
        }
        fputc((i + 1) % 9 == 0 || i + 1 == n ? '\n' : ' ', f);
    }
}

static void vtk_write_array_xml(FILE *f, const vtk_array *a, td_vtk_encoding enc, uint64_t *offset)
{
    fprintf(f, "        <DataArray type=\"%s\" Name=\"%s\" NumberOfComponents=\"%d\" format=\"%s\"",
            vtk_type_names[a->type], a->name, a->components, enc == TD_VTK_RAW ? "appended" : "ascii");
    if (enc == TD_VTK_RAW) {
        fprintf(f, " offset=\"%llu\"/>\n", (unsigned long long)*offset);
        *offset += 8 + vtk_array_bytes(a);
    } else {
        fprintf(f, ">\n");
        vtk_write_ascii_values(f, a);
        fprintf(f, "        </DataArray>\n");
    }
}

static void vtk_write_appended(FILE *f, const vtk_array *a)
{
    uint64_t n = vtk_array_bytes(a);
    fwrite(&n, 8, 1, f);
    fwrite(a->data, 1, n, f);
}

static td_status vtk_write_piece(const char *path, const vtk_piece *p, td_vtk_encoding enc, td_error *err)
{
    uint32_t one = 1;
    unsigned char little;
    memcpy(&little, &one, 1);
    if (enc == TD_VTK_RAW && little != 1)
        return td_error_set(err, TD_ERR_RUNTIME, "%s: raw VTK output is little-endian; this host is not", path);
    char tmp[1100];
    snprintf(tmp, sizeof tmp, "%s.tmp", path);
    FILE *f = fopen(tmp, "wb");
    if (!f) return td_error_set(err, TD_ERR_RUNTIME, "%s: cannot write VTK file: %s", path, strerror(errno));

    uint64_t offset = 0;
    fprintf(f, "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" "
               "byte_order=\"LittleEndian\" header_type=\"UInt64\">\n  <UnstructuredGrid>\n");
    fprintf(f, "    <Piece NumberOfPoints=\"%lld\" NumberOfCells=\"%lld\">\n", (long long)p->points, (long long)p->cells);
    fprintf(f, "      <PointData>\n");
    for (int i = 0; i < p->point_data_count; ++i) vtk_write_array_xml(f, &p->point_data[i], enc, &offset);
    fprintf(f, "      </PointData>\n      <CellData>\n");
    for (int i = 0; i < p->cell_data_count; ++i) vtk_write_array_xml(f, &p->cell_data[i], enc, &offset);
    fprintf(f, "      </CellData>\n      <Points>\n");
    vtk_write_array_xml(f, &p->points_xyz, enc, &offset);
    fprintf(f, "      </Points>\n      <Cells>\n");
    vtk_write_array_xml(f, &p->connectivity, enc, &offset);
    vtk_write_array_xml(f, &p->offsets, enc, &offset);
    vtk_write_array_xml(f, &p->types, enc, &offset);
    fprintf(f, "      </Cells>\n    </Piece>\n  </UnstructuredGrid>\n");
    if (enc == TD_VTK_RAW) {
        fprintf(f, "  <AppendedData encoding=\"raw\">\n   _");
        for (int i = 0; i < p->point_data_count; ++i) vtk_write_appended(f, &p->point_data[i]);
        for (int i = 0; i < p->cell_data_count; ++i) vtk_write_appended(f, &p->cell_data[i]);
        vtk_write_appended(f, &p->points_xyz);
        vtk_write_appended(f, &p->connectivity);
        vtk_write_appended(f, &p->offsets);
        vtk_write_appended(f, &p->types);
        fprintf(f, "\n  </AppendedData>\n");
    }
    fprintf(f, "</VTKFile>\n");
    bool ok = !ferror(f);
    ok = (fclose(f) == 0) && ok;
    if (!ok || rename(tmp, path) != 0) {
        remove(tmp);
        return td_error_set(err, TD_ERR_RUNTIME, "%s: cannot write VTK file: %s", path, strerror(errno));
    }
    return TD_OK;
}

/* cells: `per_cell` consecutive points each, of VTK cell type `type` */
static void vtk_piece_cells(vtk_piece *p, const int64_t *conn, int64_t cells, int per_cell, unsigned char type)
{
    p->cells = cells;
    p->connectivity = vtk_array_new("connectivity", VTK_I64, 1, cells * per_cell);
    p->offsets = vtk_array_new("offsets", VTK_I64, 1, cells);
    p->types = vtk_array_new("types", VTK_U8, 1, cells);
    int64_t *c = (int64_t *)p->connectivity.data, *o = (int64_t *)p->offsets.data;
    for (int64_t i = 0; i < cells * per_cell; ++i) c[i] = conn ? conn[i] : i;
    for (int64_t i = 0; i < cells; ++i) o[i] = (i + 1) * per_cell;
    memset(p->types.data, type, (size_t)cells);
}

td_status vtk_write_particles(const char *path, const td_vtk_particles *in, td_vtk_encoding enc, td_error *err)
{
    vtk_piece p;
    memset(&p, 0, sizeof p);
    int n = in->count;
    p.points = n;
    p.points_xyz = vtk_array_vec("Points", in->position, n);
    p.point_data[p.point_data_count++] = vtk_array_copy("radius", VTK_F64, in->radius, n);
    if (in->velocity.comp[0]) p.point_data[p.point_data_count++] = vtk_array_vec("velocity", in->velocity, n);
    if (in->force.comp[0]) p.point_data[p.point_data_count++] = vtk_array_vec("force", in->force, n);
    if (in->angular_velocity.comp[0])
        p.point_data[p.point_data_count++] = vtk_array_vec("angular_velocity", in->angular_velocity, n);
    if (in->tag) p.point_data[p.point_data_count++] = vtk_array_copy("tag", VTK_I32, in->tag, n);
    if (in->material) p.point_data[p.point_data_count++] = vtk_array_copy("material", VTK_I32, in->material, n);
    vtk_piece_cells(&p, NULL, n, 1, 1 /* VTK_VERTEX */);
    td_status st = vtk_write_piece(path, &p, enc, err);
    vtk_piece_free(&p);
    return st;
}

td_status vtk_write_dem(const char *path, const td_particles *ps, td_vtk_encoding enc, td_error *err)
{
    td_particles_view v = particles_view(ps);
    td_vtk_particles p = {
        .count = v.count,
        .position = vtk_vec_soa(v.x, v.y, v.z),
        .radius = v.radius,
        .velocity = vtk_vec_soa(v.vx, v.vy, v.vz),
        .force = vtk_vec_soa(v.fx, v.fy, v.fz),
        .angular_velocity = vtk_vec_soa(v.wx, v.wy, v.wz),
        .tag = v.tag,
        .material = v.material,
    };
    if (!v.has_forces) memset(&p.force, 0, sizeof p.force);  /* not kept at that step: no field */
    return vtk_write_particles(path, &p, enc, err);
}

td_status vtk_write_meshes(const char *path, const td_vtk_mesh_part *parts, int part_count, td_vtk_encoding enc,
                           td_error *err)
{
    int64_t nv = 0, nt = 0;
    for (int k = 0; k < part_count; ++k) nv += parts[k].mesh->vertex_count, nt += parts[k].mesh->triangle_count;
    vtk_piece p;
    memset(&p, 0, sizeof p);
    p.points = nv;
    p.points_xyz = vtk_array_new("Points", VTK_F64, 3, nv);
    p.cell_data[p.cell_data_count++] = vtk_array_new("body", VTK_I32, 1, nt);
    int64_t *conn = td_alloc((size_t)(3 * nt + 1) * sizeof(int64_t));
    double *xyz = (double *)p.points_xyz.data;
    int32_t *body = (int32_t *)p.cell_data[0].data;
    int64_t v0 = 0, t0 = 0;
    for (int k = 0; k < part_count; ++k) {
        const td_mesh *m = parts[k].mesh;
        for (int i = 0; i < m->vertex_count; ++i) {
            td_vec3 w = pose_apply(parts[k].pose, m->vertices[i]);
            xyz[3 * (v0 + i)] = w.x, xyz[3 * (v0 + i) + 1] = w.y, xyz[3 * (v0 + i) + 2] = w.z;
        }
        for (int t = 0; t < m->triangle_count; ++t) {
            for (int c = 0; c < 3; ++c) conn[3 * (t0 + t) + c] = v0 + m->triangles[3 * t + c];
            body[t0 + t] = parts[k].body;
        }
        v0 += m->vertex_count;
        t0 += m->triangle_count;
    }
    vtk_piece_cells(&p, conn, nt, 3, 5 /* VTK_TRIANGLE */);
    td_free(conn);
    td_status st = vtk_write_piece(path, &p, enc, err);
    vtk_piece_free(&p);
    return st;
}

/* ---- .pvd ----------------------------------------------------------------------------------- */

typedef struct td_pvd_entry {
    double time;   /* s */
    int part;
    char file[256];
} td_pvd_entry;

struct td_pvd {
    char path[1024];
    td_pvd_entry *entries;
    int count, capacity;
};

td_pvd *vtk_pvd_open(const char *path, td_error *err)
{
    td_pvd *pvd = td_calloc(1, sizeof *pvd);
    snprintf(pvd->path, sizeof pvd->path, "%s", path);
    if (vtk_pvd_add(pvd, 0.0, -1, NULL, err) != TD_OK) { /* writes the empty collection */
        td_free(pvd);
        return NULL;
    }
    return pvd;
}

td_status vtk_pvd_add(td_pvd *pvd, double time, int part, const char *file, td_error *err)
{
    if (file) {
        TD_RESERVE(pvd->entries, pvd->capacity, pvd->count + 1);
        td_pvd_entry *e = &pvd->entries[pvd->count++];
        e->time = time;
        e->part = part;
        snprintf(e->file, sizeof e->file, "%s", file);
    }
    char tmp[1100];
    snprintf(tmp, sizeof tmp, "%s.tmp", pvd->path);
    FILE *f = fopen(tmp, "w");
    if (!f) return td_error_set(err, TD_ERR_RUNTIME, "%s: cannot write ParaView collection: %s", pvd->path, strerror(errno));
    fprintf(f, "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"1.0\" byte_order=\"LittleEndian\">\n"
               "  <Collection>\n");
    for (int i = 0; i < pvd->count; ++i)
        fprintf(f, "    <DataSet timestep=\"%.17g\" group=\"\" part=\"%d\" file=\"%s\"/>\n", pvd->entries[i].time,
                pvd->entries[i].part, pvd->entries[i].file);
    fprintf(f, "  </Collection>\n</VTKFile>\n");
    bool ok = !ferror(f);
    ok = (fclose(f) == 0) && ok;
    if (!ok || rename(tmp, pvd->path) != 0) {
        remove(tmp);
        return td_error_set(err, TD_ERR_RUNTIME, "%s: cannot write ParaView collection: %s", pvd->path, strerror(errno));
    }
    return TD_OK;
}

void vtk_pvd_close(td_pvd *pvd)
{
    if (!pvd) return;
    td_free(pvd->entries);
    td_free(pvd);
}
