#!/bin/sh
# bench/case_dt.sh CASE.json [TRACKDEM]: prints the case's own step (s), read from the summary of a
# 1 ms run; exit 2 when the case cannot run for 1 ms (its sensor windows start later): then give
# the step by hand. Shared by bench/converge.sh and bench/ensemble.sh.
set -eu
case_file=$1
trackdem=${2:-./trackdem}
probe=$(mktemp -d)
trap 'rm -rf "$probe"' EXIT
"$trackdem" run "$case_file" --out "$probe/o" --set duration=1e-3 --quiet >/dev/null 2>&1 || true
[ -f "$probe/o/summary.json" ] || { echo "$case_file does not run for 1 ms (sensor windows?): give DT" >&2; exit 2; }
python3 -c "import json; print(json.load(open('$probe/o/summary.json'))['dt'])"
