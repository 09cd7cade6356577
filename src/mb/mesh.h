/* src/mb/mesh.h: triangle meshes read strictly from STL (binary, ASCII) and OBJ files. */
#ifndef TD_MESH_H
#define TD_MESH_H

#include <stdint.h>

#include "core/core.h"
#include "vec3.h"

typedef struct td_mesh {
    int vertex_count;
    td_vec3 *vertices;      /* m, mesh frame (after the case's scale) */
    int triangle_count;
    int32_t *triangles;     /* 3 vertex indices per triangle, counter-clockwise seen from outside */
} td_mesh;

/* Reads an STL (binary or ASCII, detected from the content) or OBJ (by extension) file, scaling
   every coordinate by scale (e.g. 0.001 for a file in mm). Shared vertices of STL files are
   welded. A truncated file, or one whose header lies about its triangle count, is bad input:
   TD_ERR_INPUT with a message naming the file and what is wrong; *mesh is then untouched. */
td_status mesh_read(const char *path, double scale, td_mesh *mesh, td_error *err);
void mesh_free(td_mesh *mesh);

#endif
