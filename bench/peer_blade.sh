#!/bin/sh
# bench/peer_blade.sh: trackdem against LIGGGHTS on a flowing case, side by side in one run.
#
#   sh bench/peer_blade.sh [STEPS]          # STEPS timed (default 3000), after WARM=300 untimed
#   LIGGGHTS=/path/to/lmp_mpi sh bench/peer_blade.sh   # another LIGGGHTS binary (default: liggghts)
#   BLADE_BED=OUT/blade_start.bed sh bench/peer_blade.sh   # a saved starting bed (else made once, cached)
#
# The case is cases/soilbin_blade.json: a blade (a triangle mesh) dragged at 0.05 m/s, 25 mm deep,
# through ~1.1e4 settled spheres in a bin with end walls, periodic across. Unlike the settle case
# (bench/peer.sh: a static bed, no rebuilds, no walls but the floor) grains flow ahead of a moving
# mesh wall, so neighbour-list rebuilds, re-sorting and the mesh wall's contacts count. Both codes
# start from the very same particles (the bed trackdem saves after the cut and re-settling,
# converted by bench/liggghts/soilbin_bed2data.py with positions, velocities and spins), with the
# same law: Hertz-Mindlin, e = 0.5, mu = 0.5, LIGGGHTS' damping mapping and LIGGGHTS' own tangential
# cap (trackdem's tangential_cap liggghts, which runs in the batched pair kernel as the default does).
# Timed: wall time per step of WARM + STEPS steps after the untimed WARM ones; LIGGGHTS' last
# "Loop time", trackdem's `bench case` (world step and sensor sampling, no files written; LIGGGHTS
# computes the blade's force every step and writes nothing). Interleaved (LIGGGHTS 1 rank, trackdem
# 1 thread, LIGGGHTS 2 ranks, trackdem 2 threads) so that machine noise hits both; the load average
# before each run and each process's CPU seconds are recorded. Appends to
# bench/results/<host>/blade_peer.csv and prints the ratios. LIGGGHTS is a benchmark peer only.
set -eu
STEPS=${1:-3000}
WARM=${WARM:-300}
ROOT=$(cd "$(dirname "$0")/.." && pwd)
LIGGGHTS=${LIGGGHTS:-liggghts}
TRACKDEM=${TRACKDEM:-$ROOT/trackdem}
CASE=$ROOT/cases/soilbin_blade.json
command -v "$LIGGGHTS" >/dev/null || { echo "peer_blade.sh: $LIGGGHTS not found (apt-get install -y liggghts, or LIGGGHTS=/path/to/lmp_mpi)" >&2; exit 2; }
[ -x "$TRACKDEM" ] || { echo "peer_blade.sh: $TRACKDEM missing (make)" >&2; exit 2; }
LAW="--set soil_bin.tangential_cap=\"liggghts\" --set soil_bin.damping_mapping=\"liggghts\""

CACHE=${XDG_CACHE_HOME:-$ROOT/build}/trackdem-peer
mkdir -p "$CACHE"
# the cached bed is named by the case's checksum: a changed case (its bin, its recipe) makes its own
CASE_SUM=$(cksum < "$CASE" | cut -d' ' -f1)
BED=${BLADE_BED:-$CACHE/blade_start-$CASE_SUM.bed}
if [ ! -f "$BED" ]; then
    echo "peer_blade.sh: making the starting bed once (rain, settle, cut at 0.05 m, re-settle: a few minutes) -> $BED" >&2
    # shellcheck disable=SC2086
    eval "\"$TRACKDEM\" run \"$CASE\" --quiet --threads 2 --out \"$CACHE/bed_run\" $LAW \
        --set duration='\"2e-5 s\"' --set 'sensors[0].window=[\"0 s\",\"2e-5 s\"]' --set 'sensors[1].window=[\"0 s\",\"2e-5 s\"]' \
        --set output.vtk_interval=0 --set soil_bin.save_bed='\"blade_start.bed\"'" >&2
    mv "$CACHE/bed_run/blade_start.bed" "$BED"
fi

WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
python3 "$ROOT/bench/liggghts/soilbin_bed2data.py" "$BED" "$WORK/blade_start.data" >&2
N=$(awk '/ atoms$/ { print $1; exit }' "$WORK/blade_start.data")

HOST=$(hostname)
mkdir -p "$ROOT/bench/results/$HOST"
OUT=$ROOT/bench/results/$HOST/blade_peer.csv
[ -f "$OUT" ] || echo "date,code,n,workers,steps,warm,loop_s,ms_per_step,particle_steps_per_s,contacts_per_particle,rebuilds,load1,process_cpu_s" > "$OUT"
DATE=$(date -u +%Y-%m-%dT%H:%M)

lig() {  # $1 = ranks
    load=$(cut -d' ' -f1 /proc/loadavg)
    if [ "$1" -gt 1 ]; then run="mpirun --allow-run-as-root --oversubscribe -np $1 $LIGGGHTS"; else run=$LIGGGHTS; fi
    (cd "$WORK" && /usr/bin/time -f "%U %S" -o "$WORK/cpu.txt" $run -in "$ROOT/bench/liggghts/blade_peer.in" \
        -var data "$WORK/blade_start.data" -var stl "$ROOT/meshes/blade_periodic.stl" -var nsteps "$STEPS" -var nwarm "$WARM" \
        -log log.lammps > screen.txt 2>&1) || { tail -n 20 "$WORK/screen.txt" >&2; exit 1; }
    loop=$(grep -a '^Loop time' "$WORK/log.lammps" | tail -1 | awk '{print $4}')
    z=$(grep -a 'BLADE_PEER_DONE' "$WORK/log.lammps" | tail -1 | sed 's/.*contacts_per_particle=\([^ ]*\).*/\1/')
    ms=$(awk -v s="$STEPS" -v t="$loop" 'BEGIN { printf "%.4g", 1e3 * t / s }')
    pss=$(awk -v n="$N" -v s="$STEPS" -v t="$loop" 'BEGIN { printf "%.4g", n * s / t }')
    rb=$(grep -a '^Neighbor list builds' "$WORK/log.lammps" | tail -1 | awk '{print $NF}')  # of the timed run
    cpu=$(awk '{ printf "%.2f", $1 + $2 }' "$WORK/cpu.txt")
    echo "$DATE,liggghts,$N,$1,$STEPS,$WARM,$loop,$ms,$pss,$z,$rb,$load,$cpu" >> "$OUT"
    echo "$ms"
}
td() {  # $1 = threads
    load=$(cut -d' ' -f1 /proc/loadavg)
    # the loaded bed as it was saved: no second cut, no re-settling
    line=$(eval "/usr/bin/time -f '%U %S' -o \"$WORK/cpu.txt\" \"$TRACKDEM\" bench case \"$CASE\" $LAW \
        --set soil_bin.load_bed='\"$BED\"' --set soil_bin.cut_height=0 --set soil_bin.resettle_time=0 \
        --warm $WARM --steps $STEPS --threads $1")
    ms=$(echo "$line" | sed 's/.*"ms_per_step":\([^,]*\).*/\1/')
    pss=$(echo "$line" | sed 's/.*"particle_steps_per_s":\([^,]*\).*/\1/')
    n=$(echo "$line" | sed 's/.*"particles":\([^,]*\).*/\1/')
    z=$(echo "$line" | sed 's/.*"contacts_per_particle":\([^,]*\).*/\1/')
    rb=$(echo "$line" | sed 's/.*"rebuilds":\([^,]*\).*/\1/')
    loop=$(awk -v s="$STEPS" -v m="$ms" 'BEGIN { printf "%.4g", s * m / 1e3 }')
    cpu=$(awk '{ printf "%.2f", $1 + $2 }' "$WORK/cpu.txt")
    echo "$DATE,trackdem,$n,$1,$STEPS,$WARM,$loop,$ms,$pss,$z,$rb,$load,$cpu" >> "$OUT"
    echo "$line" >&2
    echo "$ms"
}
l1=$(lig 1); t1=$(td 1); l2=$(lig 2); t2=$(td 2)
awk -v l1="$l1" -v t1="$t1" -v l2="$l2" -v t2="$t2" -v n="$N" -v s="$STEPS" 'BEGIN {
    printf "blade, %d grains, %d steps: ms per step LIGGGHTS 1 rank %.4g, 2 ranks %.4g; trackdem 1 thread %.4g, 2 threads %.4g\n", n, s, l1, l2, t1, t2
    printf "ratio LIGGGHTS/trackdem time per step: 1 vs 1 %.2f, 2 vs 2 %.2f; trackdem 1->2 threads speed-up %.2f\n", l1 / t1, l2 / t2, t1 / t2 }'
