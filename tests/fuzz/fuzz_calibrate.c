/* tests/fuzz/fuzz_calibrate.c: the SOIL.json reader of `trackdem calibrate` (src/io/calibrate_file.c)
 * on arbitrary text. Its sections (plate, shear, shear_plate, set) are read before the soil case
 * they name, so every input reaches them; the seeds name the soil case by its absolute path
 * (scripts/fuzz.sh), so the accepted ones go on to load it. A refusal must be a message that
 * starts with the file's path (exit 2's contract). */
#include "core/core.h"
#include "fuzz_util.h"
#include "io/calibrate_file.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size > 1 << 16) return 0;
    const char *path = fuzz_file(data, size, ".json");
    if (!path) return 0;
    td_calibrate_spec s;
    td_error err = {0};
    if (calibrate_file_load(path, &s, &err) != TD_OK && strncmp(err.msg, path, strlen(path)) != 0) abort();
    unlink(path);
    return 0;
}
