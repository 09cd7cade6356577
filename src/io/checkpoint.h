/* src/io/checkpoint.h: the checkpoint file (docs/checkpoints.md): a versioned, checksummed
 * container of tagged sections, each one subsystem's run state (core/state_io.h streams), written
 * atomically and refused, with a message that says why, when it is not this build's, not this
 * case's, truncated or corrupt.
 *
 * Layout (little-endian host order, the build that wrote it reads it):
 *   offset  size
 *        0     8  magic "TDCKPT\r\n"
 *        8     4  uint32 format version (TD_CHECKPOINT_VERSION)
 *       12     4  uint32 header size (128)
 *       16    64  build id, NUL-padded (compiler, flags and a checksum of the sources: the Makefile)
 *       80     8  uint64 case hash: FNV-1a 64 of the case as run (params_json, after --set)
 *       88     8  int64  step
 *       96     8  double time (s)
 *      104     8  uint64 payload length
 *      112     8  uint64 FNV-1a 64 of the payload
 *      120     8  uint64 FNV-1a 64 of bytes 0..119
 *      128     .  sections: uint32 tag, uint32 0, uint64 length, length bytes; each tag once
 */
#ifndef TD_CHECKPOINT_H
#define TD_CHECKPOINT_H

#include <stddef.h>
#include <stdint.h>

#include "core/core.h"
#include "core/state_io.h"

enum { TD_CHECKPOINT_VERSION = 4, TD_CHECKPOINT_HEADER_SIZE = 128, TD_CHECKPOINT_BUILD_MAX = 64 };
enum { TD_CHECKPOINT_SECTION_MAX = 16 };

/* Section tags: four characters. */
#define TD_CHECKPOINT_TAG(a, b, c, d) ((uint32_t)(a) | (uint32_t)(b) << 8 | (uint32_t)(c) << 16 | (uint32_t)(d) << 24)

/* The file names in a run's folder: the last checkpoint, and the one before it. */
#define TD_CHECKPOINT_FILE "checkpoint.tdc"
#define TD_CHECKPOINT_PREV_FILE "checkpoint.prev.tdc"

/* This build's id (baked in by the Makefile). */
const char *checkpoint_build_id(void);
/* The case hash of a case as run (its params_json). */
uint64_t checkpoint_case_hash(const char *params_json);

/* Sections being collected for one file. */
typedef struct td_checkpoint_writer {
    td_state_out payload;
    int section_count;
} td_checkpoint_writer;

void checkpoint_writer_add(td_checkpoint_writer *w, uint32_t tag, const td_state_out *section);
/* Writes dir/checkpoint.tdc atomically: to a temporary file, fsync, the old one kept as
   dir/checkpoint.prev.tdc (a hard link, so checkpoint.tdc never goes missing), rename, fsync of the
   folder. A failure is TD_ERR_RUNTIME and leaves the previous checkpoint in place. */
td_status checkpoint_writer_save(const td_checkpoint_writer *w, const char *dir, uint64_t case_hash, int64_t step,
                                 double time, td_error *err);
void checkpoint_writer_free(td_checkpoint_writer *w);

typedef struct td_checkpoint_section {
    uint32_t tag;
    size_t offset, length;  /* in data */
} td_checkpoint_section;

/* A checkpoint read and checked: header, size, checksums, sections. */
typedef struct td_checkpoint {
    char path[1024];
    uint8_t *data;              /* the whole file (owned unless borrowed from the caller) */
    size_t size;
    bool owns_data;
    char build[TD_CHECKPOINT_BUILD_MAX + 1];
    uint64_t case_hash;
    int64_t step;
    double time;
    td_checkpoint_section sections[TD_CHECKPOINT_SECTION_MAX];
    int section_count;
} td_checkpoint;

/* Reads and checks path. Refusals are TD_ERR_INPUT with "path: checkpoint ...: why" (not a
   checkpoint, another format version, another build, truncated, corrupt). */
td_status checkpoint_open(const char *path, td_checkpoint *ck, td_error *err);
/* The same over bytes in memory (borrowed; name is used in messages). check_build and
   check_sums off let the fuzzer reach the sections behind them. */
td_status checkpoint_parse(const uint8_t *data, size_t size, const char *name, bool check_build, bool check_sums,
                           td_checkpoint *ck, td_error *err);
/* Whether the checkpoint was written for the case as run (its hash); TD_ERR_INPUT naming both otherwise. */
td_status checkpoint_check_case(const td_checkpoint *ck, uint64_t case_hash, const char *case_path, td_error *err);
/* A stream over section tag, named what in messages; a missing section is TD_ERR_INPUT. */
td_status checkpoint_section(const td_checkpoint *ck, uint32_t tag, const char *what, td_state_in *in, td_error *err);
bool checkpoint_has_section(const td_checkpoint *ck, uint32_t tag);
void checkpoint_free(td_checkpoint *ck);

#endif
