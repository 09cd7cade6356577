/* src/io/case_internal.h: what the section readers (src/io/case_<section>.c) share: the reader
 * state and the checked getters. Only src/io includes this (it shows cJSON).
 *
 * Every getter names the JSON path in its message, converts unit strings through units_parse and
 * returns false once an error is set (first error wins), so a reader can chain them and bail out
 * with `if (!ok) return false;` at the end.
 */
#ifndef TD_CASE_INTERNAL_H
#define TD_CASE_INTERNAL_H

#include <cJSON.h>
#include <stdbool.h>

#include "case.h"
#include "params.h"

enum { CASE_PATH_MAX = 256 };

typedef struct case_parts case_parts;

typedef struct case_reader {
    const char *file;        /* the case path as given, for messages */
    char dir[512];           /* its folder, for relative mesh paths */
    td_case *c;
    td_error *err;
    char (*mesh_names)[TD_NAME_MAX];  /* names of c->meshes, for shapes of type mesh */
    const cJSON *root;       /* the case as read (merged from its parts, after --set) */
    case_parts *parts;       /* which file each node came from; NULL for a case without parts */
    const cJSON *blame;      /* the node the next case_fail is about, when not the one at its path */
} case_reader;

/* A section reader: fills r->c from the value of its top-level key (NULL when absent). */
typedef bool (*case_section_fn)(case_reader *r, const cJSON *value, const char *path);

/* "file: path: message" as TD_ERR_INPUT; always returns false. In a case made of parts the file is
   the part that holds the value at path (r->blame, when set, instead). */
bool case_fail(case_reader *r, const char *path, const char *fmt, ...) __attribute__((format(printf, 3, 4)));

/* Child paths: "bodies" + 2 -> "bodies[2]"; "bodies[2]" + "mass" -> "bodies[2].mass". */
void case_path_index(char *out, const char *path, int index);
void case_path_key(char *out, const char *path, const char *key);

/* A short text of a JSON value for "got ..." (truncated). */
void case_describe(const cJSON *v, char *out, int size);

/* Checks that obj is an object whose keys are all in allowed (plus "why" and "comment"), with no
   key twice; an unknown key's message suggests the nearest valid one. */
bool case_check_keys(case_reader *r, const char *path, const cJSON *obj, const char *const *allowed, int count);
bool case_expect_object(case_reader *r, const char *path, const cJSON *v);
bool case_expect_array(case_reader *r, const char *path, const cJSON *v, int min_count);

/* A number or unit string of quantity q (exponent: see units_parse), checked against bound. */
bool case_number(case_reader *r, const char *path, const cJSON *v, td_quantity q, double exponent,
                 td_bound bound, double *out);
/* Optional member: when absent *out is left as it is (the default). */
bool case_opt_number(case_reader *r, const char *path, const cJSON *obj, const char *key, td_quantity q,
                     td_bound bound, double *out);
bool case_req_number(case_reader *r, const char *path, const cJSON *obj, const char *key, td_quantity q,
                     td_bound bound, double *out);
/* [x, y, z] of numbers or unit strings, or one string "0 0 -9.81 m/s^2". */
bool case_vec3(case_reader *r, const char *path, const cJSON *v, td_quantity q, td_vec3 *out);
bool case_opt_vec3(case_reader *r, const char *path, const cJSON *obj, const char *key, td_quantity q, td_vec3 *out);
/* A non-zero vector, normalized. */
bool case_opt_direction(case_reader *r, const char *path, const cJSON *obj, const char *key, td_vec3 *out);
/* [w, x, y, z] (unit within 1e-6, then normalized) or {axis, angle}. */
bool case_opt_orientation(case_reader *r, const char *path, const cJSON *obj, const char *key, td_quat *out);
bool case_opt_int(case_reader *r, const char *path, const cJSON *obj, const char *key, double lo, double hi, double *out);
bool case_opt_bool(case_reader *r, const char *path, const cJSON *obj, const char *key, bool *out);
/* A string member shorter than TD_NAME_MAX; required when the key must be present. */
bool case_name(case_reader *r, const char *path, const cJSON *obj, const char *key, bool required, char *out);
/* One of choices (count of them): its index in *out. */
bool case_choice(case_reader *r, const char *path, const cJSON *obj, const char *key, const char *const *choices,
                 int count, int *out);

/* obj[key] names a row of a registry (laws, element kinds, sensor kinds) of count rows, row i
   called name_at(i): its index in *out, or an error listing the rows. */
bool case_registry(case_reader *r, const char *path, const cJSON *obj, const char *key, const char *what, int count,
                   const char *(*name_at)(int), int *out);

/* case_read_params with extra keys that the caller reads itself ("law", "materials", ...). */
bool case_params(case_reader *r, const char *path, const cJSON *obj, const td_param_desc *desc, int desc_count,
                 void *base, const char *const *extra_keys, int extra_count);

/* Index of name in the case's materials / bodies, or -1 with an error naming what exists. */
int case_material_index(case_reader *r, const char *path, const char *name);
int case_body_index(case_reader *r, const char *path, const char *name);

/* A file's whole text (NUL-terminated), or NULL with the fault (errno tells why it cannot open). */
typedef enum case_text_fault { CASE_TEXT_OK, CASE_TEXT_CANNOT_OPEN, CASE_TEXT_READ_ERROR, CASE_TEXT_NUL } case_text_fault;
char *case_file_text(const char *path, case_text_fault *fault);
/* "file:line:col<after>: malformed JSON near '...'" for cJSON's error position where in text. */
void case_malformed(td_error *err, const char *file, const char *after, const char *text, const char *where);

/* Cases from parts (src/io/case_parts.c): merges the parts named by *root's "include" with *root
   (which it replaces), noting where each node came from; no-op without "include". */
bool case_parts_expand(case_reader *r, cJSON **root);
void case_parts_free(case_reader *r);
/* The label of the part that the node at path (or r->blame) came from, "file (included by case)";
   false when it is the case file itself. Clears r->blame. */
bool case_blame(case_reader *r, const char *path, char *label, size_t size);
/* The folder of the file that wrote node (for paths in it, as mesh files). */
void case_dir_of(case_reader *r, const cJSON *node, char *out, size_t size);

/* The section readers (one file each). */
bool case_read_materials(case_reader *r, const cJSON *v, const char *path);
bool case_read_meshes(case_reader *r, const cJSON *v, const char *path);
bool case_read_bodies(case_reader *r, const cJSON *v, const char *path);
bool case_read_contacts(case_reader *r, const cJSON *v, const char *path);
bool case_read_elements(case_reader *r, const cJSON *v, const char *path);
bool case_read_sensors(case_reader *r, const cJSON *v, const char *path);
bool case_read_soil_bin(case_reader *r, const cJSON *v, const char *path);  /* case_particles.c */
/* src/io/case_track.c */
bool case_read_vehicle(case_reader *r, const cJSON *v, const char *path);
bool case_read_terrain(case_reader *r, const cJSON *v, const char *path);
bool case_read_analytic(case_reader *r, const cJSON *v, const char *path);  /* src/io/case_analytic.c */

#endif
