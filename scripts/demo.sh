#!/bin/sh
# make demo: runs the weeder crossing one exciter (cases/weeder_exciter_g5.json: V = 0.50 m/s over a
# 60 mm tube) end to end and says where its outputs are. DEMO_CASE and DEMO_OUT choose another case
# or folder. A run that fails (instability) still leaves valid outputs up to the failure, and they are
# listed too; the exit code is the run's.
TRACKDEM=${1:-./trackdem}
CASE=${DEMO_CASE:-cases/weeder_exciter_g5.json}
OUT=${DEMO_OUT:-out/demo}
echo "trackdem demo: $CASE -> $OUT"
"$TRACKDEM" run "$CASE" --out "$OUT"
rc=$?
echo
[ $rc -eq 0 ] || echo "the run stopped early (exit $rc); its outputs up to then:"
echo "outputs:"
[ -e "$OUT/summary.json" ] && echo "  $OUT/summary.json   every sensor's statistics, its window (t0, t1) and amplitude"
[ -e "$OUT/series.csv" ] && echo "  $OUT/series.csv     every sensor over time"
for f in "$OUT"/plots/*.png; do
    [ -e "$f" ] && echo "  $f"
done
[ -e "$OUT/vtk" ] && echo "  $OUT/vtk/run.pvd    open in ParaView"
[ -e "$OUT/plots/rear_roller_az.png" ] &&
    echo "rear_roller_az.png: rear-roller vertical acceleration, the shaded band is the exciter crossing"
[ -e "$OUT/plots/tension.png" ] && echo "tension.png: track tension at the sprocket, idler and rear roller stations"
exit $rc
