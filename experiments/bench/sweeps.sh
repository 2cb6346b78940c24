#!/usr/bin/env bash
# Old against new in one run on this machine: wall-clock times of one periodic point (and its
# instruction count, where valgrind is installed), the canonical sweep, its periodic variants
# alone and `make calibrate` (its six calibrations), for the same run files, with the gait binary given (new) and with one built
# from the commit OLD (default: the commit before the speed work of issue 30) in a git worktree
# under target/bench. The two alternate, so that a drift of the machine's speed falls on both.
# Every run writes into a fresh folder under target/bench; nothing committed is touched. The
# outputs of old and new are compared and the differing points listed (see docs/BENCHMARKS.md for
# what changed and why).
# Usage: experiments/bench/sweeps.sh [path to the new gait binary]   (OLD=<commit> to choose)
set -euo pipefail
cd "$(dirname "$0")/../.."
new=${1:-target/release/gait}
old_commit=${OLD:-1cdbaaacbcbd0dbb246ded415c8997c61af494ee}
out=target/bench
rm -rf "$out/runs" && mkdir -p "$out/runs"

# The old binary, built once per commit in its own worktree and target folder.
old_src="$out/old-src"
old="$out/old-target/release/gait"
if [ "$(git -C "$old_src" rev-parse HEAD 2>/dev/null || true)" != "$(git rev-parse "$old_commit")" ]; then
    git worktree remove --force "$old_src" 2>/dev/null || rm -rf "$old_src"
    git worktree prune
    git worktree add --detach "$old_src" "$old_commit" >/dev/null
fi
(cd "$old_src" && CARGO_TARGET_DIR="$PWD/../old-target" cargo build --release --locked --quiet --bin gait)

seconds() { # seconds COMMAND...: runs COMMAND quietly, prints "wall-clock CPU" seconds (CPU: user + system, every thread)
    local t
    t=$(mktemp)
    /usr/bin/time -f "%e %U %S" -o "$t" "$@" >/dev/null 2>&1
    awk '{ printf "%.2f %.2f", $1, $2 + $3 }' "$t"
    rm -f "$t"
}
ratio() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.2f", b / a }'; }
calibrations="kuo-fixed-fraction kuo-hip-travel kuo-periodic kuo-split hip-spring-split hip-spring-hip-travel"
calibrate_all() { # calibrate_all BINARY FOLDER
    local c
    for c in $calibrations; do
        "$1" calibrate "experiments/calibrate-$c.json" --out "$2/$c"
    done
}
export -f calibrate_all
export calibrations

echo "old: $old_commit; new: $(git rev-parse HEAD)$(git diff --quiet HEAD -- crates || echo ' + uncommitted changes')"
echo "machine: $(nproc) cores, $(awk '/MemTotal/ { printf "%.0f GiB", $2 / 1048576 }' /proc/meminfo)"
echo
point=(optimize experiments/optimal-gait.json --speed 1.3 --variant improved.thesis.periodic)
export point_args="${point[*]}"
echo "| what (same run file, 2 threads) | old wall s | new wall s | new / old | old CPU s | new CPU s | new / old |"
echo "|---|---|---|---|---|---|---|"
row() { # row LABEL "OLD_WALL OLD_CPU" "NEW_WALL NEW_CPU"
    set -- "$1" $2 $3
    echo "| $1 | $2 | $4 | $(ratio "$2" "$4") | $3 | $5 | $(ratio "$3" "$5") |"
}
# The point: three rounds of 11 runs each, old and new alternating; the median round.
for bin in old new; do : >"$out/runs/point-$bin"; done
for _ in 1 2 3; do
    for bin in old new; do
        b=$old && [ $bin = new ] && b=$new
        seconds bash -c 'for _ in 1 2 3 4 5 6 7 8 9 10 11; do "$0" $point_args; done' "$b" >>"$out/runs/point-$bin"
        echo >>"$out/runs/point-$bin"
    done
done
per_point() { sort -g "$1" | sed -n 2p | awk '{ printf "%.4f %.4f", $1 / 11, $2 / 11 }'; }
row "one periodic point: improved.thesis.periodic at 1.3 m/s (median of 3 rounds of 11)" "$(per_point "$out/runs/point-old")" "$(per_point "$out/runs/point-new")"
# The same point's instructions (callgrind): the same count for the same binary and input
# whatever else the machine is doing, where the timings above scatter by up to 30 %.
instructions() { # instructions BINARY: millions of instructions of the point
    local f
    f=$(mktemp)
    valgrind --tool=callgrind --callgrind-out-file="$f" "$1" $point_args >/dev/null 2>&1
    awk '/^summary:/ { printf "%.1f", $2 / 1e6 }' "$f"
    rm -f "$f"
}
if command -v valgrind >/dev/null; then
    i_old=$(instructions "$old")
    i_new=$(instructions "$new")
    echo "| the same point, millions of instructions (callgrind) | $i_old | $i_new | $(ratio "$i_old" "$i_new") | | | |"
else
    echo "| the same point, millions of instructions | valgrind not installed | | | | | |"
fi
sweep_one() { "$1" sweep experiments/optimal-gait.json --out "$2"; }
export -f sweep_one
mean() { awk -v a="$1" -v b="$2" 'BEGIN { split(a, x, " "); split(b, y, " "); printf "%.2f %.2f", (x[1] + y[1]) / 2, (x[2] + y[2]) / 2 }'; }
# The sweep and the calibrations: old, new, new, old (a drift of the machine's speed that is
# linear in time falls equally on both), the mean of each binary's two runs. The second runs
# write into NAME-2 and must give the first runs' results.
abba() { # abba LABEL FUNCTION NAME
    local a1 b1 b2 a2
    a1=$(seconds bash -c "$2 \"\$0\" \"\$1\"" "$old" "$out/runs/$3-old")
    b1=$(seconds bash -c "$2 \"\$0\" \"\$1\"" "$new" "$out/runs/$3-new")
    b2=$(seconds bash -c "$2 \"\$0\" \"\$1\"" "$new" "$out/runs/$3-new-2")
    a2=$(seconds bash -c "$2 \"\$0\" \"\$1\"" "$old" "$out/runs/$3-old-2")
    row "$1 (mean of 2, old-new-new-old; CPU s: old ${a1#* }, ${a2#* }, new ${b1#* }, ${b2#* })" "$(mean "$a1" "$a2")" "$(mean "$b1" "$b2")"
}
abba "canonical sweep (experiments/optimal-gait.json)" sweep_one sweep
# The canonical sweep's periodic points alone (what issue 30 measures per periodic point): the
# run file with only its periodic variants (all of them, then those without the split push-off,
# the point's closure), written into the runs folder with its linked files' paths made relative
# to there.
periodic_run() { # periodic_run FILE SUFFIX: the variants whose closure is periodic and whose name ends in SUFFIX
    python3 - experiments/optimal-gait.json "$1" "$2" <<'EOF'
import json, os, sys
src, dst, suffix = sys.argv[1], sys.argv[2], sys.argv[3]
run = json.load(open(src))
here, there = os.path.dirname(os.path.abspath(src)), os.path.dirname(os.path.abspath(dst))
run["variants"] = [
    v for v in run["variants"]
    if v.get("timing", {}).get("closure") == "periodic" and v["name"].endswith(suffix)
]
for v in run["variants"]:
    for link in ("kuo_calibration", "hip_spring_calibration", "parameters_from_fit"):
        if link in v:
            v[link] = os.path.relpath(os.path.join(here, v[link]), there)
json.dump(run, open(dst, "w"), indent=2)
print(len(run["variants"]))
EOF
}
n_all=$(periodic_run "$out/runs/periodic-all.json" "")
n_plain=$(periodic_run "$out/runs/periodic-plain.json" ".periodic")
sweep_periodic_all() { "$1" sweep target/bench/runs/periodic-all.json --out "$2"; }
sweep_periodic_plain() { "$1" sweep target/bench/runs/periodic-plain.json --out "$2"; }
export -f sweep_periodic_all sweep_periodic_plain
abba "the canonical sweep's $n_all periodic variants alone" sweep_periodic_all periodic-all
abba "the canonical sweep's $n_plain periodic variants without the split push-off alone" sweep_periodic_plain periodic-plain
# The same periodic variants' instructions, which no drift of the machine touches: callgrind on
# a sweep of three of their speeds, one thread, old and new side by side (about 10 minutes; the
# count does not depend on the other core's load).
if command -v valgrind >/dev/null; then
    three=(sweep target/bench/runs/periodic-all.json --set 'speeds_m_s=[0.8,1.3,1.8]' --threads 1)
    for bin in old new; do
        b=$old && [ $bin = new ] && b=$new
        valgrind --tool=callgrind --callgrind-out-file="$out/runs/periodic-three-$bin.callgrind" \
            "$b" "${three[@]}" --out "$out/runs/periodic-three-$bin" >/dev/null 2>&1 &
    done
    wait
    count() { awk '/^summary:/ { printf "%.0f", $2 / 1e6 }' "$out/runs/periodic-three-$1.callgrind"; }
    echo "| the $n_all periodic variants at 0.8, 1.3 and 1.8 m/s (one thread), millions of instructions (callgrind) | $(count old) | $(count new) | $(awk -v a="$(count old)" -v b="$(count new)" 'BEGIN { printf "%.3f", b / a }') | | | |"
fi
abba "make calibrate (the six calibrations)" calibrate_all calibrate
echo
# What changed between old and new: the canonical points whose status or optimum differ (beyond
# 1e-8 relative), and the calibrated coefficients.
python3 - "$out/runs" $calibrations <<'EOF'
import json, sys
runs, calibrations = sys.argv[1], sys.argv[2:]
load = lambda p: json.load(open(p))
# A calibration's file and its coefficient's field.
kind = lambda c: ("hip_spring.json", "hip_spring_coefficient") if c.startswith("hip-spring") else ("kuo.json", "kuo_coefficient")
old, new = (load(f"{runs}/sweep-{b}/summary.json")["points"] for b in ("old", "new"))
changed = 0
for a, b in zip(old, new):
    ca, cb = a.get("cost_J_per_m"), b.get("cost_J_per_m")
    moved = ca is not None and cb is not None and abs(ca - cb) > 1e-8 * abs(ca)
    if a["status"] != b["status"] or moved or (ca is None) != (cb is None):
        changed += 1
        print(f"- {a['variant']} at {a['speed_m_s']} m/s: {a['status'][:60]} {ca} -> {b['status'][:60]} {cb} J/m")
print(f"{changed} of {len(old)} canonical points differ in status or by more than 1e-8 in cost")
# Each binary's second runs repeat its first (everything but the provenance).
def result(path):
    value = load(path)
    value.pop("provenance", None)
    return value
for b in ("old", "new"):
    files = [f"sweep-{b}{{}}/summary.json"] + [
        f"calibrate-{b}{{}}/{c}/{kind(c)[0]}" for c in calibrations
    ]
    differ = [f.format("") for f in files if result(f"{runs}/{f.format('')}") != result(f"{runs}/{f.format('-2')}")]
    print(f"- {b}: the second runs repeat the first" if not differ else f"- {b}: the second runs differ in {differ}")
for c in calibrations:
    name, field = kind(c)
    a, b = (load(f"{runs}/calibrate-{s}/{c}/{name}")[field] for s in ("old", "new"))
    print(f"- calibration {c}: coefficient {a} -> {b} (relative change {abs(b - a) / abs(a):.1e})")
EOF
