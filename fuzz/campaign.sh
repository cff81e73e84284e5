#!/usr/bin/env bash
# Fuzzing campaign: builds the targets once, then runs each for a set time, one job at a time,
# and prints per target the executions, coverage (edges), features, corpus size and crashes,
# as a Markdown table.
#
#   fuzz/campaign.sh [SECONDS_PER_TARGET] [TARGET...]
#
# Defaults: 300 s each over every target; SECONDS_PER_TARGET may also be given per target as
# TARGET=SECONDS. Corpora grow in fuzz/corpus/TARGET (seeded from
# fuzz/seeds/TARGET), crashes land in fuzz/artifacts/TARGET, logs in fuzz/logs/TARGET.log.
# Environment: FUZZ_TOOLCHAIN (default `stable`: `-s none` needs no nightly), FUZZ_NICE
# (default 15: the campaign yields the CPU to everything else).
# Inputs are capped (-max_len) per target: the parser's cost grows with the input and its
# error recovery faster than that, and the grammar-aware `gen_check` reaches deep programs
# from a few hundred bytes, so a cap buys executions without losing depth.
# The built binaries are run directly, not through `cargo fuzz run`: an edit to the sources
# during a campaign must not rebuild (or change) the targets half-way.
set -euo pipefail
cd "$(dirname "$0")"
default_secs=${1:-300}
shift || true
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(parse check gen_check fmt_idempotent scenario plan)
toolchain=${FUZZ_TOOLCHAIN:-stable}
nice_level=${FUZZ_NICE:-15}
mkdir -p logs corpus artifacts
max_len() {
    case $1 in
        parse) echo 128 ;;
        check|fmt_idempotent|gen_check) echo 256 ;;
        *) echo 4096 ;;
    esac
}
nice -n "$nice_level" cargo "+$toolchain" fuzz build -s none -O >/dev/null
bin_dir=target/$(rustc "+$toolchain" -vV | sed -n 's/^host: //p')/release
echo "| target | time | executions | exec/s | coverage (edges) | features | corpus | crashes |"
echo "|---|---|---:|---:|---:|---:|---:|---:|"
for spec in "${targets[@]}"; do
    t=${spec%%=*}
    secs=${spec#*=}
    [ "$secs" != "$spec" ] || secs=$default_secs
    mkdir -p "corpus/$t" "artifacts/$t"
    dict=()
    case $t in parse|check|fmt_idempotent) dict=(-dict=mbl.dict) ;; esac
    # gen_check's bytes are choices, not text: let it use the whole length from the start.
    case $t in gen_check) dict=(-len_control=0) ;; esac
    seeds=()
    [ -d "seeds/$t" ] && seeds=("seeds/$t")
    set +e
    nice -n "$nice_level" "$bin_dir/$t" "corpus/$t" "${seeds[@]}" \
        "${dict[@]}" -max_total_time="$secs" -max_len="$(max_len "$t")" -rss_limit_mb=2048 \
        -timeout=10 -print_final_stats=1 -artifact_prefix="artifacts/$t/" >"logs/$t.log" 2>&1
    set -e
    execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "logs/$t.log" | grep -o '[0-9]*$' || echo 0)
    line=$(grep -E '^#[0-9]+.*(DONE|pulse|NEW|REDUCE)' "logs/$t.log" | tail -1)
    cov=$(echo "$line" | grep -o 'cov: [0-9]*' | grep -o '[0-9]*' || echo 0)
    ft=$(echo "$line" | grep -o 'ft: [0-9]*' | grep -o '[0-9]*' || echo 0)
    corp=$(echo "$line" | grep -o 'corp: [0-9]*' | grep -o '[0-9]*' || echo 0)
    crashes=$(find "artifacts/$t" -type f | wc -l)
    echo "| \`$t\` | ${secs} s | ${execs:-0} | $(( ${execs:-0} / secs )) | ${cov:-0} | ${ft:-0} | ${corp:-0} | $crashes |"
done
