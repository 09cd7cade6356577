#!/bin/sh
# tests/same_bits.sh: the check that a refactor is a refactor (issue 12: "the same bits before and
# after"). It runs the reference cases with one binary from one tree, and compares two such records.
#
#   sh tests/same_bits.sh record TREE BIN OUT   run every case below from TREE (its cases/) with BIN
#   sh tests/same_bits.sh compare OLD NEW       compare two records; exit 1 on any difference
#
# Per case it keeps series.csv (compared byte for byte), summary.json without its wall-clock fields
# (wall_s, rtf, profile) and without params (compared byte for byte), and params alone with its keys
# sorted (compared byte for byte: the same content, whatever the key order a merge of parts gives),
# plus the stdout of the analytic models that read the same cases. Runs are on one thread (the
# results are the same on any count, SPEC 6; one thread keeps the machine free for others).
# weeder_exciter_g5 and harvester_v10 run their whole duration, the other cases a short one.
set -u

record() {
    tree=$1 bin=$2 out=$3
    mkdir -p "$out"
    out=$(cd "$out" && pwd)
    cd "$tree" || exit 2
    # name | overrides
    cat >"$out/cases.txt" <<'EOF'
weeder_exciter_g5|
harvester_v10|
weeder_exciter_g1|--set duration=0.3
weeder_exciter_g2|--set duration=0.3
weeder_exciter_g3|--set duration=0.3
weeder_exciter_g4|--set duration=0.3
weeder_exciter_g6|--set duration=0.3
weeder_exciter_g7|--set duration=0.3
weeder_exciter_g8|--set duration=0.3
weeder_exciter_g9|--set duration=0.3
harvester_v02|--set duration=2.6
harvester_v04|--set duration=2.6
harvester_v06|--set duration=2.6
harvester_v08|--set duration=2.6
harvester_v12|--set duration=2.6
harvester_v14|--set duration=2.6
harvester_v16|--set duration=2.6
harvester_v18|--set duration=2.6
harvester_v20|--set duration=2.6
roller_drop|
soilbin_settle|--set duration=0.05
soilbin_blade|--set duration=0.02 --set sensors[0].window=[0,0.02] --set sensors[1].window=[0,0.02]
EOF
    while IFS='|' read -r name sets; do
        d="$out/$name"
        rm -rf "$d.run"
        mkdir -p "$d"
        # shellcheck disable=SC2086  # the overrides are words
        "$bin" run "cases/$name.json" --out "$d.run" --threads 1 --quiet $sets >"$d/run.stdout" 2>"$d/run.stderr"
        echo "$?" >"$d/rc"
        if [ -f "$d.run/series.csv" ]; then cp "$d.run/series.csv" "$d/series.csv"; fi
        if [ -f "$d.run/summary.json" ]; then
            jq 'del(.wall_s, .rtf, .profile, .params)' "$d.run/summary.json" >"$d/summary.json"
            jq -S '.params' "$d.run/summary.json" >"$d/params.json"
        fi
        rm -rf "$d.run"
        echo "$name: exit $(cat "$d/rc")"
    done <"$out/cases.txt"
    for g in 1 2 3 4 5 6 7 8 9; do
        "$bin" analytic tcpca --case "cases/weeder_exciter_g$g.json" >"$out/analytic_tcpca_g$g.txt" 2>&1
    done
    for v in 02 04 06 08 10 12 14 16 18 20; do
        "$bin" analytic harvester --case "cases/harvester_v$v.json" >"$out/analytic_harvester_v$v.txt" 2>&1
    done
    "$bin" analytic tension --case cases/miner_tension.json --table2 >"$out/analytic_tension.txt" 2>&1
    echo "analytic: done"
}

compare() {
    old=$1 new=$2 bad=0 same=0
    for f in $(cd "$old" && find . -type f | sort); do
        if cmp -s "$old/$f" "$new/$f"; then
            same=$((same + 1))
        else
            echo "DIFFERS: $f"
            diff "$old/$f" "$new/$f" | head -20
            bad=$((bad + 1))
        fi
    done
    for f in $(cd "$new" && find . -type f | sort); do
        [ -f "$old/$f" ] || { echo "ONLY IN NEW: $f"; bad=$((bad + 1)); }
    done
    echo "same_bits: $same files identical, $bad different"
    [ "$bad" -eq 0 ]
}

case "${1:-}" in
record) [ $# -eq 4 ] || { echo "usage: $0 record TREE BIN OUT" >&2; exit 2; }; record "$2" "$3" "$4" ;;
compare) [ $# -eq 3 ] || { echo "usage: $0 compare OLD NEW" >&2; exit 2; }; compare "$2" "$3" ;;
*) echo "usage: $0 record TREE BIN OUT | compare OLD NEW" >&2; exit 2 ;;
esac
