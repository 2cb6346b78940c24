#!/usr/bin/env bash
# Wall-clock times of the canonical sweep (1 and 2 threads) and of `make calibrate`, with exact
# gradients and with central differences (the method before issue 15), on this machine in one
# run. Each sweep writes to a fresh folder under target/bench; nothing committed is touched.
# Usage: experiments/bench/sweeps.sh [path to the gait binary]
set -euo pipefail
cd "$(dirname "$0")/../.."
gait=${1:-target/release/gait}
out=target/bench
rm -rf "$out" && mkdir -p "$out"
seconds() { # seconds COMMAND...: runs COMMAND quietly, prints its wall-clock seconds
    local t0 t1
    t0=$(date +%s.%N)
    "$@" >/dev/null 2>&1
    t1=$(date +%s.%N)
    awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.1f", b - a }'
}
echo "| what | gradients | wall-clock s |"
echo "|---|---|---|"
for gradients in exact central-differences; do
    for threads in 2 1; do
        s=$(RAYON_NUM_THREADS=$threads seconds "$gait" sweep experiments/optimal-gait.json \
            --set gradients=$gradients --out "$out/sweep-$gradients-$threads")
        echo "| canonical sweep, $threads thread(s) | $gradients | $s |"
    done
    total=0
    for c in fixed-fraction hip-travel periodic; do
        s=$(seconds "$gait" calibrate experiments/calibrate-kuo-$c.json \
            --set gradients=$gradients --out "$out/calibrate-$gradients-$c")
        echo "| calibrate $c, 2 threads | $gradients | $s |"
        total=$(awk -v a="$total" -v b="$s" 'BEGIN { printf "%.1f", a + b }')
    done
    echo "| make calibrate (the three), 2 threads | $gradients | $total |"
done
