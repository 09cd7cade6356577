#!/bin/sh
# bench/vehicles.sh [THREADS...]: the vehicle cases' speed, as docs/integrator.md's tables quote it:
# weeder_exciter_g5, harvester_v10 and miner_tension run in full (`trackdem run CASE --threads T
# --quiet`) on each thread count (default 1 and 2), one JSON line each: wall time, real-time
# factor, steps, microseconds per step and per shoe-step (the shoes counted from the case's
# tracks, a mirrored track twice), the integrator's substeps and Newton iterations, and the load
# average before the run. A benchmark, not a test: it asserts nothing. Take its figures on a quiet
# machine (load average near 0), one run at a time: about 2 minutes per thread count.
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
trackdem=${TRACKDEM:-$root/trackdem}
out=${TMPDIR:-/tmp}/trackdem-vehicles.$$
mkdir -p "$out"
[ $# -gt 0 ] || set -- 1 2
for t in "$@"; do
    for c in weeder_exciter_g5 harvester_v10 miner_tension; do
        load=$(cut -d' ' -f1 /proc/loadavg 2>/dev/null || echo nan)
        "$trackdem" run "$root/cases/$c.json" --out "$out/${c}_$t" --threads "$t" --quiet
        python3 - "$out/${c}_$t/summary.json" "$c" "$t" "$load" <<'PY'
import json, sys
path, case, threads, load = sys.argv[1], sys.argv[2], int(sys.argv[3]), sys.argv[4]
s = json.load(open(path))
shoes = 0
for tr in s.get('params', {}).get('vehicle', {}).get('tracks', []):
    n = tr.get('shoes', {}).get('count', 0)
    shoes += n * (2 if tr.get('mirror') else 1)
r = s['results']
us_step = 1e6 * s['wall_s'] / s['steps']
print(json.dumps({'bench': 'vehicle', 'case': case, 'threads': threads, 'wall_s': round(s['wall_s'], 2),
                  'rtf': round(s['rtf'], 4), 'steps': s['steps'], 'us_per_step': round(us_step, 1),
                  'shoes': shoes, 'us_per_shoe_step': round(us_step / shoes, 2) if shoes else None,
                  'substeps': r['integrator_substeps']['value'], 'iterations': r['integrator_iterations']['value'],
                  'load_average': load}))
PY
    done
done
rm -rf "$out"
