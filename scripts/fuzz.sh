#!/bin/sh
# scripts/fuzz.sh BUILD SECONDS|smoke: runs every libFuzzer harness BUILD/fuzz/fuzz_<reader> (made
# by `make fuzz`) for SECONDS each, or, for `smoke`, a fixed 20000 inputs from seed 1 on an empty
# corpus (the same inputs on every machine, so CI fails only where a local smoke fails). Before
# that it replays the harness's saved regressions (tests/fuzz/regress/<reader>/: every crash, leak
# or hang found once, kept as an input that must now pass). Seeds: the project's own files
# (cases/, cases/parts/, tests/bad/, meshes/, the unit texts found in the cases), so the fuzzer
# starts from inputs the readers accept. The working corpus grows in BUILD/corpus/<reader> (not
# committed); a new crash is written to BUILD/artifacts/ and fails the run. Prints, per harness:
# executions, executions per second, coverage (libFuzzer's cov: edges) and crashes.
set -u
build=${1:?usage: scripts/fuzz.sh BUILD SECONDS|smoke}
secs=${2:-60}
if [ "$secs" = smoke ]; then limit="-runs=20000 -seed=1"; else limit="-max_total_time=$secs"; fi
root=$(cd "$(dirname "$0")/.." && pwd)
export TD_FUZZ_ROOT="$root"  # fuzz_checkpoint builds its worlds from tests/ckpt/
mkdir -p "$build/corpus" "$build/seeds" "$build/artifacts"
failed=0
summary=""

seed_dir() {  # seed_dir READER: fills and prints the seed directory of READER
    d="$build/seeds/$1"
    rm -rf "$d" && mkdir -p "$d"
    case $1 in
    fuzz_case)
        for f in "$root"/cases/*.json "$root"/cases/parts/*.json "$root"/tests/bad/*.json; do
            [ -f "$f" ] && cp "$f" "$d/$(basename "$f")"
        done
        printf -- '--set dt="20 us"\n{"dt": "1e-5 s", "bodies": []}\n' > "$d/set_dt" ;;
    fuzz_sweep)
        cp "$root"/cases/miner_l16_analytic.json "$d/" ;;
    fuzz_calibrate)
        # the soil case by its absolute path: the input is read from /dev/shm
        for f in "$root"/cases/calibrate/soilbin_sand*.json "$root"/tests/bad/calibrate/*.json; do
            [ -f "$f" ] && sed "s#\"soil\": *\"[^\"]*soilbin_blade.json\"#\"soil\": \"$root/cases/soilbin_blade.json\"#" \
                "$f" > "$d/$(basename "$f")"
        done ;;
    fuzz_mesh)
        for f in "$root"/meshes/*.stl "$root"/tests/bad/meshes/*.stl; do
            [ -f "$f" ] && { printf '\000' > "$d/$(basename "$f")"; cat "$f" >> "$d/$(basename "$f")"; }
        done
        for f in "$root"/meshes/*.obj "$root"/tests/bad/meshes/*.obj; do
            [ -f "$f" ] && { printf '\001' > "$d/$(basename "$f")"; cat "$f" >> "$d/$(basename "$f")"; }
        done ;;
    fuzz_units)
        # every quoted value with a unit in the cases, under a few quantity selectors
        i=0
        grep -ho '"[-0-9.][-0-9.e]* [^"]*"' "$root"/cases/*.json "$root"/cases/parts/*.json | sort -u | head -200 |
        while read -r q; do
            i=$((i + 1))
            t=$(printf '%s' "$q" | tr -d '"')
            for sel in 1 10 11 12 14 16; do printf "\\$(printf '%03o' "$sel")%s" "$t" > "$d/u_${i}_$sel"; done
        done ;;
    fuzz_bed) ;;  # the harness writes valid beds itself (TD_FUZZ_SEED_DIR)
    fuzz_checkpoint) ;;  # the harness writes real checkpoints itself (TD_FUZZ_SEED_DIR; cases from TD_FUZZ_ROOT)
    esac
    echo "$d"
}

# A dictionary of the JSON keys and names the cases use (libFuzzer splices them into inputs: a
# mutated case then reaches the sections' readers instead of failing at an unknown key).
dict="$build/case.dict"
{
    grep -ho '"[A-Za-z_][A-Za-z0-9_]*"' "$root"/cases/*.json "$root"/cases/parts/*.json "$root"/tests/bad/*.json \
        "$root"/cases/calibrate/*.json |
        sort -u | sed 's/^"\(.*\)"$/"\\"\1\\""/'
    for t in '"{"' '"}"' '"["' '"]"' '":"' '","' '"true"' '"null"' '"1e308"' '"-1"' '"0"' '" m"' '" mm"' '" s"' '" us"' '" N"' '" kg"' '" deg"'; do echo "$t"; done
} > "$dict"

for h in "$build"/fuzz/fuzz_*; do
    [ -x "$h" ] || continue
    name=$(basename "$h")
    reg="$root/tests/fuzz/regress/$name"
    corpus="$build/corpus/$name"
    [ "$secs" = smoke ] && { corpus="$build/corpus-smoke/$name"; rm -rf "$corpus"; }
    mkdir -p "$corpus"
    seeds=$(seed_dir "$name")
    log="$build/$name.log"
    # 1. the regressions: each saved input once
    if [ -d "$reg" ] && [ -n "$(ls -A "$reg" 2>/dev/null)" ]; then
        if ! "$h" -rss_limit_mb=2048 -timeout=20 "$reg"/* > "$log.regress" 2>&1; then
            echo "fuzz: $name: a saved regression fails again:"; tail -30 "$log.regress"
            failed=1
        fi
    fi
    # 2. fuzzing for secs seconds
    extra=""
    case $name in fuzz_case|fuzz_sweep|fuzz_calibrate) extra="-dict=$dict" ;; esac
    TD_FUZZ_SEED_DIR="$seeds" "$h" $limit $extra -rss_limit_mb=2048 -timeout=10 -print_final_stats=1 \
        -artifact_prefix="$build/artifacts/$name-" "$corpus" "$seeds" > "$log" 2>&1
    rc=$?
    runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
    speed=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
    cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1 | cut -d' ' -f2)
    crashes=$(ls "$build/artifacts" 2>/dev/null | grep -c "^$name-")
    line=$(printf '%-15s %10s execs %7s/s  cov %6s  crashes %s' "$name" "${runs:-?}" "${speed:-?}" "${cov:-?}" "$crashes")
    echo "fuzz: $line"
    summary="$summary$line
"
    if [ "$rc" -ne 0 ]; then
        echo "fuzz: $name stopped with exit $rc:"; grep -E "ERROR|SUMMARY|==[0-9]+==|artifact" "$log" | head -20
        failed=1
    fi
done
printf '\nfuzz summary (%s):\n%s' "$([ "$secs" = smoke ] && echo "smoke: 20000 inputs each, seed 1" || echo "$secs s each")" "$summary"
[ "$failed" -eq 0 ] || { echo "fuzz: failures above; reproduce with BUILD/fuzz/<harness> <artifact>"; exit 1; }
