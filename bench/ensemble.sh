#!/bin/sh
# bench/ensemble.sh CASE.json N [DT] [THREADS]: the convergence check for a chaotic run. A
# tracked vehicle whose plates and teeth land on wheels, or that tips over an obstacle while its
# track slips, is sensitive to its initial state: two runs that differ at rounding level part
# within about a second (docs/integrator.md), so one run's peak is a sample, at any step. This
# runs N copies of CASE at DT and N at DT/4 (default: the case's step), copy k with the vehicle
# moved by k nm along x (ENSEMBLE_SET overrides: a --set key=value whose value holds K, replaced
# by k; default vehicle.position=[Ke-9,0,0]), and prints every sensor statistic as the mean and
# the standard deviation over each ensemble, the difference of the two means in % and over its
# standard error (sd_a^2/N + sd_b^2/N)^(1/2). ENSEMBLE_QUARTER_SET: one more --set key=value for
# the dt/4 runs only (the harvester's quarter step needs Newton at 1e-7 m/s: docs/integrator.md,
# session 12). ENSEMBLE_JOBS=2 runs two at a time. The step is converged for a statistic when the
# ensembles agree: within 5 % and within about 2 standard errors. A benchmark: asserts nothing.
set -eu
case_file=${1:?usage: bench/ensemble.sh CASE.json N [DT_seconds] [THREADS]}
n=${2:?usage: bench/ensemble.sh CASE.json N [DT_seconds] [THREADS]}
threads=${4:-1}
trackdem=${TRACKDEM:-./trackdem}
set_tpl=${ENSEMBLE_SET:-vehicle.position=[Ke-9,0,0]}
out=${TMPDIR:-/tmp}/trackdem-ensemble.$$
mkdir -p "$out"
dt=${3:-}
[ -n "$dt" ] || dt=$(sh "$(dirname "$0")/case_dt.sh" "$case_file" "$trackdem")
quarter=$(python3 -c "print($dt / 4)")
echo "ensemble: $case_file, $n runs at dt = $dt s and $n at dt/4 = $quarter s, $threads thread(s), '$set_tpl'" >&2
# ENSEMBLE_JOBS=2: two runs at a time (one per core with THREADS 1; a vehicle gains nothing from
# a second thread, docs/integrator.md), the same statistics in half the wall time
jobs=${ENSEMBLE_JOBS:-1}
one_run() {  # which k
    s=$(echo "$set_tpl" | sed "s/K/$2/g")
    step=$dt
    [ "$1" = b ] && step=$quarter
    if [ "$1" = b ] && [ -n "${ENSEMBLE_QUARTER_SET:-}" ]; then
        "$trackdem" run "$case_file" --out "$out/$1$2" --set dt="$step" --set "$s" --set "$ENSEMBLE_QUARTER_SET" \
            --threads "$threads" --quiet
    else
        "$trackdem" run "$case_file" --out "$out/$1$2" --set dt="$step" --set "$s" --threads "$threads" --quiet
    fi
}
k=0 running=0
while [ "$k" -lt "$n" ]; do
    for which in a b; do
        if [ "$jobs" -gt 1 ]; then
            { one_run "$which" "$k" || touch "$out/$which$k.failed"; } &
            running=$((running + 1))
            if [ "$running" -ge "$jobs" ]; then wait; running=0; fi
        else
            one_run "$which" "$k"
        fi
    done
    if [ "$jobs" -gt 1 ]; then echo "  copy $k started" >&2; else echo "  copy $k done" >&2; fi
    k=$((k + 1))
done
wait
for k in $(seq 0 $((n - 1))); do
    for which in a b; do
        if [ -f "$out/$which$k.failed" ] || [ ! -f "$out/$which$k/summary.json" ]; then
            echo "ensemble: run $which$k failed (its message above)" >&2
            exit 1
        fi
    done
done
python3 - "$out" "$n" "$dt" <<'PY'
import json, sys, math
out, n, dt = sys.argv[1], int(sys.argv[2]), float(sys.argv[3])
runs = {w: [json.load(open(f"{out}/{w}{k}/summary.json")) for k in range(n)] for w in "ab"}
def stat(xs):
    m = sum(xs) / len(xs)
    sd = math.sqrt(sum((x - m) ** 2 for x in xs) / (len(xs) - 1)) if len(xs) > 1 else float('nan')
    return m, sd
print(f"{'metric':40s} {'dt: mean':>11s} {'sd':>9s} {'dt/4: mean':>11s} {'sd':>9s} {'diff':>8s} {'diff/se':>8s}")
first = runs['a'][0]['sensors']
for name, s in first.items():
    keys = [k for k in ('mean', 'max', 'min', 'rms', 'min_filtered', 'max_filtered', 'amplitude') if k in s]
    for key in keys + (['filtered_interval'] if 'min_filtered' in s else []):
        def val(r):
            x = r['sensors'][name]
            return x['max_filtered'] - x['min_filtered'] if key == 'filtered_interval' else x[key]
        (ma, sa), (mb, sb) = stat([val(r) for r in runs['a']]), stat([val(r) for r in runs['b']])
        d = (ma - mb) / abs(mb) * 100 if mb else float('nan')
        se = math.sqrt((sa * sa + sb * sb) / n) if n > 1 else float('nan')
        z = abs(ma - mb) / se if se > 0 else float('nan')
        print(f"{name + '.' + key + ' [' + s['unit'] + ']':40s} {ma:11.5g} {sa:9.3g} {mb:11.5g} {sb:9.3g} {d:7.2f}% {z:8.2f}")
for w, step in (('a', dt), ('b', dt / 4)):
    wall = [r['wall_s'] for r in runs[w]]
    print(f"dt {step:.3g} s: wall {sum(wall) / len(wall):.1f} s per run, rtf {runs[w][0]['sim_time_s'] * len(wall) / sum(wall):.3g}")
PY
rm -rf "$out"
