#!/bin/sh
# scripts/memcheck.sh [SECONDS]: valgrind memcheck of the demo case (cases/weeder_exciter_g5.json,
# what `make demo` runs) on 1 thread, shortened to SECONDS of simulated time (default 1.2: the
# drop, the settle and the drive's ramp, about 8 minutes under valgrind; the whole 5.5 s takes
# about 40). The sensors' crossing windows are moved into the shortened run. Exit 9 on any
# memcheck error, the run's own exit code otherwise.
set -eu
t=${1:-1.2}
root=$(cd "$(dirname "$0")/.." && pwd)
out=${TMPDIR:-/tmp}/trackdem-memcheck.$$
win="[\"$(awk -v t="$t" 'BEGIN { print t * 5 / 6 }') s\",\"$t s\"]"
set --
for i in 0 3 4 5 6 7; do set -- "$@" --set "sensors[$i].window=$win"; done
# valgrind 3.19 decodes no AVX-512, which the native build's vector kernels use (the DEM and the
# cylinder-box manifold): memcheck runs a plain x86-64 build of the same sources (the same bits,
# Makefile DEM_ARCH) in build-memcheck/
make -C "$root" --no-print-directory TD_INNER=1 BUILD=build-memcheck DEM_ARCH= build-memcheck/trackdem >/dev/null
exec valgrind --leak-check=full --error-exitcode=9 "$root/build-memcheck/trackdem" run "$root/cases/weeder_exciter_g5.json" \
    --threads 1 --quiet --set duration="$t" "$@" --out "$out"
