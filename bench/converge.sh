#!/bin/sh
# bench/converge.sh CASE.json [DT] [THREADS]: runs CASE at the step DT (default: the case's) and at
# DT / 4 with the same integrator, and prints every sensor's statistics from both runs side by
# side with their relative difference (issue 11: a production step is one whose results do not
# move by more than 5 % when the step is quartered). Also the integrator's counters and the wall
# time of each run. A benchmark, not a test: it asserts nothing. Needs python3 for the JSON.
# CONVERGE_DURATION="10 s" runs both longer than the case (the window then runs to the end).
set -eu
case_file=${1:?usage: bench/converge.sh CASE.json [DT_seconds] [THREADS]}
threads=${3:-2}
trackdem=${TRACKDEM:-./trackdem}
out=${TMPDIR:-/tmp}/trackdem-converge.$$
mkdir -p "$out"
dt=${2:-}
[ -n "$dt" ] || dt=$(sh "$(dirname "$0")/case_dt.sh" "$case_file" "$trackdem")
quarter=$(python3 -c "print($dt / 4)")
echo "converge: $case_file at dt = $dt s and dt/4 = $quarter s on $threads thread(s)" >&2
# CONVERGE_DURATION (e.g. "10 s"): a longer run than the case's, for statistics over more periods.
# CONVERGE_QUARTER_SET (a --set key=value for the dt/4 run only): e.g. 'integrator={"type":
# "implicit", "tolerance": "1e-7 m/s"}' for the harvester, whose quarter step at the case's own
# Newton tolerance comes out with a noisier pitch (docs/integrator.md, session 12)
run_at() {
    d=$1 step=$2
    shift 2
    if [ -n "${CONVERGE_DURATION:-}" ]; then set -- "$@" --set duration="$CONVERGE_DURATION"; fi
    "$trackdem" run "$case_file" --out "$d" --set dt="$step" "$@" --threads "$threads" --quiet
}
# CONVERGE_JOBS=2: the two runs side by side (one per core with THREADS 1), in the wall time of
# the quarter step's alone
quarter_run() {
    if [ -n "${CONVERGE_QUARTER_SET:-}" ]; then
        run_at "$out/b" "$quarter" --set "$CONVERGE_QUARTER_SET"
    else
        run_at "$out/b" "$quarter"
    fi
}
if [ "${CONVERGE_JOBS:-1}" -gt 1 ]; then
    { run_at "$out/a" "$dt" || touch "$out/a.failed"; } &
    quarter_run || touch "$out/b.failed"
    wait
    for w in a b; do
        if [ -f "$out/$w.failed" ]; then echo "converge: the run $w failed (its message above)" >&2; exit 1; fi
    done
else
    run_at "$out/a" "$dt"
    quarter_run
fi
python3 - "$out/a/summary.json" "$out/b/summary.json" <<'PY'
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
print(f"{'metric':44s} {'dt':>14s} {'dt/4':>14s} {'rel. diff':>10s} {'diff/sigma':>10s}")
# diff/sigma: the difference over the two runs' combined standard error, where the statistic has
# one (a mean: block averages; an amplitude: the spread of its periods' maxima). A chaotic run
# (plates and teeth landing) is a sample of its motion: a difference of 2 sigma or less is what
# two samples of the same motion show, whatever the step.
def row(name, x, y, sx=None, sy=None):
    if x is None or y is None:
        return
    d = (x - y) / abs(y) if y else float('nan')
    z = ''
    if sx is not None and sy is not None and (sx * sx + sy * sy) > 0:
        z = f"{abs(x - y) / (sx * sx + sy * sy) ** 0.5:10.2f}"
    print(f"{name:44s} {x:14.6g} {y:14.6g} {100 * d:9.2f}% {z}")
for name, s in a['sensors'].items():
    t = b['sensors'][name]
    for key in ('mean', 'max', 'min', 'rms', 'min_filtered', 'max_filtered', 'amplitude'):
        if key in s:
            err = {'mean': 'mean_std_error', 'amplitude': 'amplitude_std_error'}.get(key)
            row(f"{name}.{key} [{s['unit']}]", s[key], t.get(key), s.get(err) if err else None,
                t.get(err) if err else None)
    if 'min_filtered' in s and s['min_filtered'] is not None and t.get('min_filtered') is not None:
        row(f"{name}.filtered_interval [{s['unit']}]", s['max_filtered'] - s['min_filtered'],
            t['max_filtered'] - t['min_filtered'])
for r in (a, b):
    res = r.get('results', {})
    keys = [k for k in res if k.startswith('integrator_')]
    print(f"dt {r['dt']:.3g} s: wall {r['wall_s']:.1f} s, rtf {r['rtf']:.3g}, " +
          ", ".join(f"{k[11:]} {res[k]['value']:.4g}" for k in keys))
PY
rm -rf "$out"
