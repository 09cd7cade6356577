#!/bin/sh
# scripts/run_cases.sh [THREADS]: runs every shipped case in cases/*.json in full, as a user would
# (`trackdem run CASE --out DIR`), and prints each one's status, wall time and real-time factor;
# exit 1 if any run fails. Sweep files (a "factors" key) are left to `trackdem sweep`. 14.5
# minutes on 2 threads of a quiet machine in session 8; the weeder's error control (session 9)
# about doubles its rows, so expect ~25. A check before a release, not part of `make test` (a
# shipped case that stopped at 0.149 s went unseen for a session because no test runs it whole).
set -u
threads=${1:-2}
root=$(cd "$(dirname "$0")/.." && pwd)
trackdem=${TRACKDEM:-$root/trackdem}
out=${TMPDIR:-/tmp}/trackdem-cases.$$
mkdir -p "$out"
failed=0
for f in "$root"/cases/*.json; do
    name=$(basename "$f" .json)
    if grep -q '"factors"' "$f"; then
        echo "$name: a sweep file (trackdem sweep), skipped"
        continue
    fi
    if "$trackdem" run "$f" --out "$out/$name" --threads "$threads" --quiet 2>"$out/$name.err"; then
        python3 -c "import json; s = json.load(open('$out/$name/summary.json')); print('$name: ok, %.1f s wall for %.3g s, real-time factor %.3g' % (s['wall_s'], s['sim_time_s'], s['rtf']))"
    else
        echo "$name: FAILED (exit $?): $(head -c 400 "$out/$name.err")"
        failed=1
    fi
done
echo "outputs in $out"
exit $failed
