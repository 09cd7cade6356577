/* src/io/case_parts.c: cases built from parts ("include"), as Chrono::Vehicle builds a vehicle from
 * its template files, and which file an error is in.
 *
 * A case (or a part) may start with
 *     "include": "parts/weeder.json"            or   "include": ["parts/a.json", "parts/b.json"]
 * at its top level only. A part is a partial case: the same keys at the same JSON paths, so an
 * error's path reads the same in the part as in the case. The merged case is what every reader,
 * every --set and summary.json's "params" see; the "include" key itself is not in it.
 *
 * 1. Order. The parts are merged in the order listed, each onto the result of those before it, and
 *    the including file's own keys last: the including file wins. A part may include parts; a path
 *    is relative to the folder of the file that names it (or absolute).
 * 2. Objects merge key by key, recursively. A key of the including file that the part has is
 *    merged into the part's value in place (the part's key order is kept); a new key is added after
 *    the part's keys. (The order matters where a reader follows it: materials and meshes are
 *    numbered in their object's order.)
 * 3. Arrays of named objects merge by "name": when every entry of the including file's (non-empty)
 *    array and of the part's array is an object with a string "name", an entry whose name the part
 *    has is merged into that entry (rule 2), and a new name is added at the end. Any other array
 *    (numbers, vectors, windows, contacts, analytic groups, an empty []) replaces the part's whole.
 *    Why by name: the weeder and harvester rows differ from their siblings inside named entries (the
 *    exciter "tube", the track "left" and its drive, the sensors "cg_ax", ...), so a row writes only
 *    {"name": "tube", "diameter": "60 mm"} instead of repeating the entry, and a replaced array would
 *    have forced a row to copy every wheel and sensor again. Arrays whose entries have no name are
 *    whole values (a vector, a window), which a row gives whole. Two entries with one name in an
 *    array that is merged are an error (which one would be meant?).
 * 4. Any other value of the including file (a number, a string, a different type) replaces the
 *    part's. There is no deletion: what not every row has does not go into a part.
 * 5. Refused with exit 2: a part that cannot be read or parsed, a part whose top level is not an
 *    object, an "include" that is not a path or a list of paths, an include cycle (a file that
 *    includes itself through its parts; one part included twice along two branches is fine), more
 *    than 16 levels or 64 files, a key given twice in one object of any file. A part reached twice
 *    (two parts that both include a third) is merged once, where it is first reached, so that it
 *    cannot undo what came between (as a header with an include guard).
 * 6. Origins. Every node of the merged tree remembers the file it came from, so case_fail names the
 *    file that holds the faulty value ("cases/parts/weeder_vehicle.json (included by
 *    cases/weeder_exciter_g5.json): vehicle.tracks[0].shoes.pitch: expected ..."); an unknown key is
 *    blamed on the file that wrote that key, a missing key on the file that made the object. A mesh
 *    file is looked up relative to the folder of the file that names it. Values set by --set, and
 *    errors found after the read (in the built world), name the case file.
 */
#include "case_internal.h"

#include <errno.h>
#include <limits.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

enum { PARTS_FILES_MAX = 64, PARTS_DEPTH_MAX = 16 };

typedef struct case_origin {
    const cJSON *node;
    int file;
} case_origin;

struct case_parts {
    char file[PARTS_FILES_MAX][512];   /* as the messages name them; [0] is the case */
    int includer[PARTS_FILES_MAX];     /* file that included file[i]; -1 for the case */
    int file_count;
    char real[PARTS_FILES_MAX][PATH_MAX];  /* real paths, for cycles and parts reached twice */
    int depth;                         /* of the file being expanded (the case: 0) */
    case_origin *origin;               /* a node freed by a later merge may come back at the same
                                          address: lookups take the latest entry */
    int origin_count, origin_cap;
};

/* ---- files and messages ------------------------------------------------------------------- */

/* "file" or "file (included by a, included by case)". */
static void file_label(const case_parts *P, int f, char *out, size_t size)
{
    size_t used = (size_t)snprintf(out, size, "%s", P->file[f]);
    for (int g = P->includer[f], first = 1; g >= 0 && used < size; g = P->includer[g], first = 0)
        used += (size_t)snprintf(out + used, size - used, "%s%s", first ? " (included by " : ", included by ", P->file[g]);
    if (f > 0 && used < size) snprintf(out + used, size - used, ")");
}

static bool parts_fail(case_reader *r, int f, const char *path, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));
static bool parts_fail(case_reader *r, int f, const char *path, const char *fmt, ...)
{
    char msg[768], label[1024];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    file_label(r->parts, f, label, sizeof label);
    if (path && path[0]) td_error_set(r->err, TD_ERR_INPUT, "%s: %s: %s", label, path, msg);
    else td_error_set(r->err, TD_ERR_INPUT, "%s: %s", label, msg);
    return false;
}

static void note_origin(case_parts *P, const cJSON *node, int f)
{
    if (P->origin_count == P->origin_cap) {
        P->origin_cap = P->origin_cap ? 2 * P->origin_cap : 1024;
        P->origin = td_realloc(P->origin, (size_t)P->origin_cap * sizeof *P->origin);
    }
    P->origin[P->origin_count++] = (case_origin){node, f};
}

static int origin_of(const case_parts *P, const cJSON *node)
{
    for (int i = P->origin_count - 1; i >= 0; --i)
        if (P->origin[i].node == node) return P->origin[i].file;
    return 0;  /* made by --set: the case's */
}

/* The deepest node of the merged tree along path ("vehicle.tracks[0].shoes.pitch"; anything that is
   not a key or an index, as " (mirrored as ...)" or "(top level)", ends the walk). */
static const cJSON *node_at(const cJSON *root, const char *path)
{
    const cJSON *node = root;
    const char *p = path;
    while (node && *p) {
        if (*p == '[') {
            char *end;
            long i = strtol(p + 1, &end, 10);
            if (end == p + 1 || *end != ']' || !cJSON_IsArray(node) || i < 0 || i >= cJSON_GetArraySize(node)) break;
            node = cJSON_GetArrayItem(node, (int)i);
            p = end + 1;
        } else {
            size_t len = strcspn(p, ".[ ");
            char key[CASE_PATH_MAX];
            if (len == 0 || len >= sizeof key || !cJSON_IsObject(node)) break;
            memcpy(key, p, len);
            key[len] = 0;
            const cJSON *child = cJSON_GetObjectItemCaseSensitive(node, key);
            if (!child) break;
            node = child;
            p += len;
        }
        if (*p == '.') ++p;
        else if (*p && *p != '[') break;
    }
    return node;
}

bool case_blame(case_reader *r, const char *path, char *label, size_t size)
{
    case_parts *P = r->parts;
    const cJSON *blame = r->blame;
    r->blame = NULL;
    if (!P) return false;
    int f = origin_of(P, blame ? blame : node_at(r->root, path));
    if (f == 0) return false;
    file_label(P, f, label, size);
    return true;
}

void case_dir_of(case_reader *r, const cJSON *node, char *out, size_t size)
{
    if (!r->parts) {
        snprintf(out, size, "%s", r->dir);
        return;
    }
    const char *file = r->parts->file[origin_of(r->parts, node)];
    const char *slash = strrchr(file, '/');
    if (!slash) snprintf(out, size, "%s", "");
    else if (slash == file) snprintf(out, size, "/");
    else snprintf(out, size, "%.*s", (int)(slash - file), file);
}

/* ---- merging ------------------------------------------------------------------------------ */

static bool check_unique_keys(case_reader *r, const cJSON *obj, int f, const char *path)
{
    for (const cJSON *it = obj->child; it; it = it->next)
        for (const cJSON *jt = obj->child; jt != it; jt = jt->next)
            if (strcmp(jt->string, it->string) == 0)
                return parts_fail(r, f, path[0] ? path : "(top level)", "key '%s' given twice", it->string);
    return true;
}

/* A copy of v (from file f) whose every node is noted as coming from f. */
static cJSON *copy_tree(case_reader *r, const cJSON *v, int f, const char *path)
{
    cJSON *n = cJSON_Duplicate(v, 0);
    note_origin(r->parts, n, f);
    if (cJSON_IsObject(v) && !check_unique_keys(r, v, f, path)) {
        cJSON_Delete(n);
        return NULL;
    }
    int i = 0;
    for (const cJSON *it = v->child; it; it = it->next, ++i) {
        char p[CASE_PATH_MAX];
        if (cJSON_IsObject(v)) case_path_key(p, path, it->string);
        else case_path_index(p, path, i);
        cJSON *c = copy_tree(r, it, f, p);
        if (!c) {
            cJSON_Delete(n);
            return NULL;
        }
        if (cJSON_IsObject(v)) cJSON_AddItemToObject(n, it->string, c);
        else cJSON_AddItemToArray(n, c);
    }
    return n;
}

static const char *entry_name(const cJSON *e)
{
    const cJSON *n = cJSON_IsObject(e) ? cJSON_GetObjectItemCaseSensitive(e, "name") : NULL;
    return cJSON_IsString(n) ? n->valuestring : NULL;
}

static bool all_named(const cJSON *a)
{
    for (const cJSON *e = a->child; e; e = e->next)
        if (!entry_name(e)) return false;
    return true;
}

static bool unique_names(case_reader *r, const cJSON *a, const char *path)
{
    int i = 0;
    for (const cJSON *e = a->child; e; e = e->next, ++i) {
        int j = 0;
        for (const cJSON *d = a->child; d != e; d = d->next, ++j)
            if (strcmp(entry_name(d), entry_name(e)) == 0) {
                char p[CASE_PATH_MAX];
                case_path_index(p, path, i);
                return parts_fail(r, origin_of(r->parts, e), p,
                                  "name '%s' already used by %s[%d] (an array of named entries is merged by name)",
                                  entry_name(e), path, j);
            }
    }
    return true;
}

static bool merge_object(case_reader *r, cJSON *base, const cJSON *over, int f, const char *path, const char *skip);

/* over (from file f) into the value base[key] (base an object or an array, slot its current value). */
static bool merge_value(case_reader *r, cJSON *parent, cJSON *slot, const cJSON *over, int f, const char *path)
{
    if (cJSON_IsObject(slot) && cJSON_IsObject(over)) return merge_object(r, slot, over, f, path, NULL);
    if (cJSON_IsArray(slot) && cJSON_IsArray(over) && over->child && all_named(slot) && all_named(over)) {
        if (!unique_names(r, slot, path)) return false;
        int i = 0;
        for (const cJSON *e = over->child; e; e = e->next, ++i) {
            char p[CASE_PATH_MAX];
            case_path_index(p, path, i);
            for (const cJSON *d = over->child; d != e; d = d->next)
                if (strcmp(entry_name(d), entry_name(e)) == 0)
                    return parts_fail(r, f, p, "name '%s' given twice in this array", entry_name(e));
            cJSON *target = NULL;
            int at = 0;
            for (cJSON *b = slot->child; b && !target; b = b->next, ++at)
                if (strcmp(entry_name(b), entry_name(e)) == 0) target = b;
            if (target) {
                case_path_index(p, path, at - 1);
                if (!merge_object(r, target, e, f, p, NULL)) return false;
            } else {
                case_path_index(p, path, cJSON_GetArraySize(slot));
                cJSON *c = copy_tree(r, e, f, p);
                if (!c) return false;
                cJSON_AddItemToArray(slot, c);
            }
        }
        return true;
    }
    cJSON *c = copy_tree(r, over, f, path);
    if (!c) return false;
    cJSON_ReplaceItemViaPointer(parent, slot, c);
    return true;
}

/* Every key of over (but skip) into base, by rules 2-4 of the header. */
static bool merge_object(case_reader *r, cJSON *base, const cJSON *over, int f, const char *path, const char *skip)
{
    if (!check_unique_keys(r, over, f, path)) return false;
    for (const cJSON *it = over->child; it; it = it->next) {
        if (skip && strcmp(it->string, skip) == 0) continue;
        char p[CASE_PATH_MAX];
        case_path_key(p, path, it->string);
        cJSON *slot = cJSON_GetObjectItemCaseSensitive(base, it->string);
        if (slot) {
            if (!merge_value(r, base, slot, it, f, p)) return false;
            continue;
        }
        cJSON *c = copy_tree(r, it, f, p);
        if (!c) return false;
        cJSON_AddItemToObject(base, it->string, c);
    }
    return true;
}

/* ---- files -------------------------------------------------------------------------------- */

static bool expand(case_reader *r, const cJSON *root, int f, cJSON *dst);

/* The part named by inc (a string at inc_path of file f) merged into dst. */
static bool include_part(case_reader *r, int f, const char *inc_path, const char *inc, cJSON *dst)
{
    case_parts *P = r->parts;
    if (P->file_count == PARTS_FILES_MAX)
        return parts_fail(r, f, inc_path, "more than %d files in one case", PARTS_FILES_MAX);
    if (P->depth == PARTS_DEPTH_MAX)
        return parts_fail(r, f, inc_path, "parts nested more than %d deep", PARTS_DEPTH_MAX);
    int g = P->file_count;
    const char *slash = strrchr(P->file[f], '/');
    char name[sizeof P->file[0]];
    if (inc[0] == '/' || !slash) snprintf(name, sizeof name, "%s", inc);
    else snprintf(name, sizeof name, "%.*s/%s", (int)(slash - P->file[f]), P->file[f], inc);
    memcpy(P->file[g], name, sizeof name);
    if (!realpath(P->file[g], P->real[g]))
        return parts_fail(r, f, inc_path, "cannot read the part '%s' (%s): %s", inc, P->file[g], strerror(errno));
    /* the files being expanded are f and its includers */
    for (int h = f; h >= 0; h = P->includer[h])
        if (strcmp(P->real[h], P->real[g]) == 0) {
            char chain[1024];
            size_t used = 0;
            for (int k = f; k >= 0 && used < sizeof chain; k = P->includer[k])
                used += (size_t)snprintf(chain + used, sizeof chain - used, "%s%s", k == f ? "" : " <- ", P->file[k]);
            return parts_fail(r, f, inc_path, "include cycle: '%s' is %s (%s)", inc,
                              h == f ? "this file itself" : "a file that includes this one", chain);
        }
    /* any other file of that path has been merged already: once is enough */
    for (int h = 0; h < g; ++h)
        if (strcmp(P->real[h], P->real[g]) == 0) return true;
    P->includer[g] = f;
    P->file_count++;
    case_text_fault fault;
    errno = 0;
    char *text = case_file_text(P->file[g], &fault);
    if (!text)
        return parts_fail(r, f, inc_path, "cannot read the part '%s' (%s): %s", inc, P->file[g],
                          fault == CASE_TEXT_CANNOT_OPEN ? strerror(errno)
                          : fault == CASE_TEXT_NUL       ? "not a text file (contains a NUL byte)"
                                                         : "read error");
    const char *where = NULL;
    cJSON *root = cJSON_ParseWithOpts(text, &where, 1);
    if (!root) {
        char label[1024];
        file_label(P, g, label, sizeof label);
        /* "file:line:col" as for the case itself, the chain of includers after it */
        const char *paren = strstr(label, " (");
        case_malformed(r->err, P->file[g], paren ? paren : "", text, where);
        td_free(text);
        return false;
    }
    td_free(text);
    bool ok = cJSON_IsObject(root) ? true : parts_fail(r, g, "(top level)", "expected an object {...}: a part is a partial case");
    if (ok) {
        ++P->depth;
        ok = expand(r, root, g, dst);
        --P->depth;
    }
    cJSON_Delete(root);
    return ok;
}

/* root (file f): its parts in order, then its own keys, into dst. */
static bool expand(case_reader *r, const cJSON *root, int f, cJSON *dst)
{
    const cJSON *inc = cJSON_GetObjectItemCaseSensitive(root, "include");
    if (cJSON_IsString(inc)) {
        if (!inc->valuestring[0]) return parts_fail(r, f, "include", "expected a part file name, got \"\"");
        if (!include_part(r, f, "include", inc->valuestring, dst)) return false;
    } else if (cJSON_IsArray(inc) && cJSON_GetArraySize(inc) > 0) {
        int i = 0;
        for (const cJSON *it = inc->child; it; it = it->next, ++i) {
            char p[CASE_PATH_MAX];
            case_path_index(p, "include", i);
            if (!cJSON_IsString(it) || !it->valuestring[0]) {
                char got[64];
                case_describe(it, got, sizeof got);
                return parts_fail(r, f, p, "expected a part file name, got %s", got);
            }
            if (!include_part(r, f, p, it->valuestring, dst)) return false;
        }
    } else if (inc) {
        char got[64];
        case_describe(inc, got, sizeof got);
        return parts_fail(r, f, "include", "expected a part file name or a list of them, got %s", got);
    }
    return merge_object(r, dst, root, f, "", "include");
}

bool case_parts_expand(case_reader *r, cJSON **root)
{
    if (!cJSON_IsObject(*root) || !cJSON_GetObjectItemCaseSensitive(*root, "include")) return true;
    case_parts *P = td_calloc(1, sizeof *P);
    r->parts = P;
    snprintf(P->file[0], sizeof P->file[0], "%s", r->file);
    P->includer[0] = -1;
    P->file_count = 1;
    if (!realpath(r->file, P->real[0])) snprintf(P->real[0], sizeof P->real[0], "%s", r->file);
    cJSON *dst = cJSON_CreateObject();
    note_origin(P, dst, 0);
    if (!expand(r, *root, 0, dst)) {
        cJSON_Delete(dst);
        return false;
    }
    cJSON_Delete(*root);
    *root = dst;
    return true;
}

void case_parts_free(case_reader *r)
{
    if (!r->parts) return;
    td_free(r->parts->origin);
    td_free(r->parts);
    r->parts = NULL;
}
