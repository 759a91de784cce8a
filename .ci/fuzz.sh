#!/usr/bin/env bash
# Bounded coverage-guided fuzzing of sinew's readers (.osim, .mot/.sto, .trc, .c3d, .anc, study TOML) with cargo fuzz
# (libFuzzer). Each target first replays its regression inputs (fuzz/regressions/<target>/, inputs
# that once crashed or hung), then fuzzes for SINEW_FUZZ_SECONDS (default 60) starting from the
# corpus kept in fuzz/corpus/<target>/ (new inputs go to a scratch folder, not the repository).
# A panic, abort, timeout (> 10 s for one input) or > 4 GiB of memory fails the run.
#
#   .ci/fuzz.sh [target...]       # SINEW_FUZZ_SECONDS=600 for the long runs quoted in the notes
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/../fuzz"
SECONDS_EACH=${SINEW_FUZZ_SECONDS:-60}
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(osim table trc orientations study scale c3d anc)
if ! command -v cargo-fuzz >/dev/null 2>&1; then
    echo "== installing cargo-fuzz"
    cargo install cargo-fuzz --locked --version 0.13.2
fi
# libFuzzer's instrumentation flags are unstable rustc options; the stable toolchain accepts them
# with RUSTC_BOOTSTRAP=1 (no nightly toolchain can be fetched here). No sanitizer: the code is safe
# Rust, and panics, aborts and stack overflows are what the targets look for.
export RUSTC_BOOTSTRAP=1
cargo fuzz build --sanitizer none -O
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
for t in "${targets[@]}"; do
    bin=target/x86_64-unknown-linux-gnu/release/$t
    if [ -d "regressions/$t" ] && [ -n "$(ls -A "regressions/$t")" ]; then
        echo "== $t: regression inputs"
        "$bin" -rss_limit_mb=4096 -timeout=10 regressions/$t/*
    fi
    mkdir -p "$scratch/$t"
    echo "== $t: fuzzing ${SECONDS_EACH}s from $(ls corpus/$t | wc -l) corpus inputs"
    "$bin" "$scratch/$t" "corpus/$t" -max_total_time="$SECONDS_EACH" -rss_limit_mb=4096 -timeout=10 \
        -max_len=65536 -print_final_stats=1 -artifact_prefix="$scratch/$t-" 2>&1 | grep -E "^(#[0-9]+ *DONE|Done|stat::number_of_executed_units|==|SUMMARY|thread)" || true
    if ls "$scratch/$t-"* >/dev/null 2>&1; then
        echo "FAIL fuzz $t: crashing input(s) kept in $scratch (copy them to fuzz/regressions/$t/)" >&2
        trap - EXIT
        exit 1
    fi
done
echo "== fuzzing passed"
