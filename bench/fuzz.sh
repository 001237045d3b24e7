#!/usr/bin/env bash
# Runs every libFuzzer target (fuzz/*_fuzzer.cpp) for SECONDS each, one after the other, and
# prints what each did: executions, executions per second, the coverage libFuzzer reached
# (cov: edges, ft: features), the corpus size (and its change) and the crashes found.
#   bench/fuzz.sh [SECONDS]            (default 60 per target)
#   FUZZ_TARGETS="obj nff" bench/fuzz.sh 30     only these targets
#   FUZZ_JOBS=2                        build parallelism (default 2)
# Builds the `fuzz` preset (clang, -fsanitize=fuzzer,address,undefined; -O1 -g without NDEBUG,
# so that the library's own asserts are fuzzed too). New inputs that reach new coverage are
# merged into tests/fuzz/corpus/<target>/, which is then minimized (libFuzzer -merge=1);
# every crash, leak, timeout or out-of-memory input is copied to tests/fuzz/crashes/<target>/.
# Both folders are replayed by the regular build's ctest (fuzz_replay_<target>): commit them.
# A target stops at its first crash: fix it, keep the input, run again.
set -euo pipefail
cd "$(dirname "$0")/.."
root="$(pwd)"

seconds="${1:-60}"
targets="${FUZZ_TARGETS:-scene_json nff obj http_request}"
jobs="${FUZZ_JOBS:-2}"
build="$root/build/fuzz"

cmake --preset fuzz >/dev/null
cmake --build --preset fuzz -j "$jobs"

# Inputs up to this size: every seed fits (the largest scene is 4 KB), and longer inputs
# only slow each execution down.
max_len=8192
results=()
for t in $targets; do
    binary="$build/fuzz/${t}_fuzzer"
    corpus="$root/tests/fuzz/corpus/$t"
    crashes="$root/tests/fuzz/crashes/$t"
    work="$build/fuzz-run/$t"
    rm -rf "$work"
    mkdir -p "$work/new" "$work/artifacts" "$corpus"
    dict=()
    [[ -f "$root/fuzz/$t.dict" ]] && dict=(-dict="$root/fuzz/$t.dict")

    echo "== $t: ${seconds}s" >&2
    # New units go to the first folder ($work/new); the committed corpus is only read.
    # -timeout: an input that takes 10 s is a hang; -rss_limit_mb / -malloc_limit_mb: a
    # request that makes us allocate 2 GB is a bug (the server's limits must stop it first).
    status=0
    "$binary" "$work/new" "$corpus" "${dict[@]}" \
        -max_total_time="$seconds" -max_len="$max_len" -timeout=10 -rss_limit_mb=2048 \
        -malloc_limit_mb=2048 -print_final_stats=1 -artifact_prefix="$work/artifacts/" \
        >"$work/log" 2>&1 || status=$?

    found=0
    for a in "$work"/artifacts/*; do
        [[ -f "$a" ]] || continue
        mkdir -p "$crashes"
        cp "$a" "$crashes/"
        found=$((found + 1))
        echo "$t: kept $(basename "$a") in tests/fuzz/crashes/$t/" >&2
    done
    if [[ $status -ne 0 && $found -eq 0 ]]; then
        echo "$t: libFuzzer exited $status with no artifact; see $work/log" >&2
        found="?"
    fi

    # The corpus is kept minimal: the seeds (seed-*, kept by name) first, then from the old
    # corpus and the new units only those that reach an edge not reached before them (edges
    # only, -use_counters=0: every branch reached stays reached, with a few hundred files
    # rather than the thousands that hit counts would keep).
    before=$(find "$corpus" -type f | wc -l)
    mkdir -p "$work/min"
    find "$corpus" -maxdepth 1 -type f -name 'seed-*' -exec cp {} "$work/min/" \;
    if "$binary" -merge=1 -use_counters=0 -max_len="$max_len" -timeout=10 -rss_limit_mb=2048 \
        "$work/min" "$corpus" "$work/new" >"$work/merge.log" 2>&1; then
        find "$corpus" -maxdepth 1 -type f -delete
        cp "$work/min/"* "$corpus/"
    else
        echo "$t: merge failed, corpus left as it was; see $work/merge.log" >&2
    fi
    after=$(find "$corpus" -type f | wc -l)

    execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$work/log" | tail -n1)
    rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$work/log" | tail -n1)
    cov=$(grep -o 'cov: [0-9]* ft: [0-9]*' "$work/log" | tail -n1 | awk '{print $2 "/" $4}')
    results+=("$t ${execs:-0} ${rate:-0} ${cov:-?} $after($(printf "%+d" $((after - before)))) $found")
done

echo
printf '%-14s %12s %9s %14s %12s %8s\n' target executions exec/s "cov/ft" corpus crashes
for r in "${results[@]}"; do
    # shellcheck disable=SC2086
    printf '%-14s %12s %9s %14s %12s %8s\n' $r
done
