#!/usr/bin/env bash
# The cavity step on the GPU at large particle counts, for a machine with a real GPU, from
# a tangent binary built beforehand (DEVELOPERS.md, "Benchmarking on a real GPU"). Each
# (preconditioner, particle count) row is a `tangent bench` of its own, smallest count
# first, all under one time budget: a row the budget cuts short costs only itself, and the
# rows before it are kept. The rows are merged into $OUT/bench/bench.json in the order one
# `tangent bench` writes them (preconditioners, then counts); the adapters, every row's
# output and what became of it go to $OUT/device-bench.log.
#
# Settings, from the environment (default in brackets):
#   OUT                           where the results go [out/device-bench]
#   TANGENT                       the tangent binary [./target/release/tangent]
#   DEVICE_BENCH_PARTICLES        particle counts, comma-separated [1000000,4000000,16000000]
#   DEVICE_BENCH_PRECONDITIONERS  comma-separated [multigrid,jacobi]
#   DEVICE_BENCH_WARMUP           untimed steps per row [1]
#   DEVICE_BENCH_STEPS            timed steps per row, at least 1 [3]
#   DEVICE_BENCH_SECONDS          the whole script's budget, in seconds [420]: a row still
#                                 running 15 s before its end is stopped (killed 10 s
#                                 later if it does not stop), and what ran is merged
#   DEVICE_BENCH_ADAPTER          the adapter whose name contains this text [the best one]
#
# Exit status: 0 when every row ran to its end, 1 when one failed, was cut short or was not
# started for want of time (bench.json holds the rows that ran all the same), 2 for a
# setting that cannot work.

set -uo pipefail

OUT=${OUT:-out/device-bench}
TANGENT=${TANGENT:-./target/release/tangent}
PARTICLES=${DEVICE_BENCH_PARTICLES:-1000000,4000000,16000000}
PRECONDITIONERS=${DEVICE_BENCH_PRECONDITIONERS:-multigrid,jacobi}
WARMUP=${DEVICE_BENCH_WARMUP:-1}
STEPS=${DEVICE_BENCH_STEPS:-3}
BUDGET=${DEVICE_BENCH_SECONDS:-420}
ADAPTER=${DEVICE_BENCH_ADAPTER:-}

fail() {
    echo "device-bench: $*" >&2
    exit 2
}

[[ -x $TANGENT ]] ||
    fail "TANGENT=$TANGENT is not an executable file (build it first: DEVELOPERS.md)"
command -v python3 >/dev/null || fail "python3 is needed to merge the rows"
whole() {
    [[ $2 =~ ^[0-9]+$ ]] || fail "$1=$2: expected a whole number"
}
whole DEVICE_BENCH_WARMUP "$WARMUP"
whole DEVICE_BENCH_STEPS "$STEPS"
((STEPS >= 1)) || fail "DEVICE_BENCH_STEPS=$STEPS: expected at least 1 timed step"
whole DEVICE_BENCH_SECONDS "$BUDGET"
[[ $PARTICLES =~ ^[0-9]+(,[0-9]+)*$ ]] ||
    fail "DEVICE_BENCH_PARTICLES=$PARTICLES: expected whole numbers, comma-separated"
[[ $PRECONDITIONERS =~ ^[a-z-]+(,[a-z-]+)*$ ]] ||
    fail "DEVICE_BENCH_PRECONDITIONERS=$PRECONDITIONERS: expected names such as" \
        "jacobi,multigrid, comma-separated"

mkdir -p "$OUT/bench" || fail "OUT=$OUT: cannot make $OUT/bench"
LOG=$OUT/device-bench.log
ROWS=$(mktemp -d) || fail "no temporary folder for the rows"
trap 'rm -rf "$ROWS"' EXIT
# Mesa's Vulkan loader looks for a runtime folder even for headless compute.
export XDG_RUNTIME_DIR=${XDG_RUNTIME_DIR:-$ROWS}
: >"$LOG"

log() {
    echo "$*" | tee -a "$LOG"
}

# A row is stopped RESERVE s before the deadline and killed KILL_AFTER s later, which
# leaves the merge its time.
RESERVE=15
KILL_AFTER=10
deadline=$((SECONDS + BUDGET))

log "device-bench: $(date -u +%Y-%m-%dT%H:%M:%SZ), $TANGENT, particles $PARTICLES," \
    "preconditioners $PRECONDITIONERS, warm-up $WARMUP, steps $STEPS, budget ${BUDGET} s"
if command -v nvidia-smi >/dev/null; then
    timeout 30 nvidia-smi --format=csv \
        --query-gpu=name,driver_version,memory.total,clocks.max.memory 2>&1 | tee -a "$LOG"
fi
timeout 60 "$TANGENT" info 2>&1 | tee -a "$LOG"
if ! grep -q "^GPU adapter 0:" "$LOG"; then
    log "device-bench: tangent info lists no GPU adapter; every row will fail"
elif grep -m1 "^GPU adapter 0:" "$LOG" | grep -q ", Cpu)"; then
    log "device-bench: the best adapter is a software one: its times say nothing about a GPU"
fi

adapter=()
[[ -n $ADAPTER ]] && adapter=(--adapter "$ADAPTER")
IFS=, read -r -a counts <<<"$PARTICLES"
IFS=, read -r -a preconditioners <<<"$PRECONDITIONERS"
status=0
for n in "${counts[@]}"; do
    for pc in "${preconditioners[@]}"; do
        row="$pc at about $n particles"
        left=$((deadline - RESERVE - SECONDS))
        if ((left <= 0)); then
            log "device-bench: $row: not started, the budget of ${BUDGET} s is spent"
            status=1
            continue
        fi
        log "device-bench: $row: up to ${left} s"
        started=$SECONDS
        timeout --kill-after="$KILL_AFTER" "$left" "$TANGENT" bench --backends gpu \
            --preconditioners "$pc" --particles "$n" --warmup "$WARMUP" --steps "$STEPS" \
            "${adapter[@]}" --out "$ROWS/$pc-$n" >>"$LOG" 2>&1
        rc=$?
        # 137 is also what a process the kernel killed for memory gives.
        if ((rc == 0)); then
            log "device-bench: $row: done in $((SECONDS - started)) s"
        elif ((rc == 124 || (rc == 137 && SECONDS - started >= left))); then
            log "device-bench: $row: cut short by the budget"
            status=1
        else
            log "device-bench: $row: failed (exit status $rc; its output is above)"
            status=1
        fi
    done
done

# The rows in the order one `tangent bench` writes them, into a temporary name renamed
# into place, as tangent writes its files.
merge=$(
    cat <<'EOF'
import json, os, sys

out, rows, preconditioners, counts = sys.argv[1:]
merged = []
for pc in preconditioners.split(","):
    for n in counts.split(","):
        path = os.path.join(rows, f"{pc}-{n}", "bench.json")
        if os.path.exists(path):
            with open(path) as f:
                merged += json.load(f)
with open(out + ".part", "w") as f:
    json.dump(merged, f, indent=2)
os.replace(out + ".part", out)
print(f"device-bench: {len(merged)} row(s) in {out}")
EOF
)
python3 -c "$merge" "$OUT/bench/bench.json" "$ROWS" "$PRECONDITIONERS" "$PARTICLES" 2>&1 |
    tee -a "$LOG"
if [[ ${PIPESTATUS[0]} == 0 ]]; then
    # The merged rows' table, fitted exponents (fit.json) and bench.png.
    "$TANGENT" bench --replot --out "$OUT/bench" 2>&1 | tee -a "$LOG"
    [[ ${PIPESTATUS[0]} == 0 ]] || { log "device-bench: the rows could not be plotted"; status=1; }
else
    log "device-bench: the rows could not be merged"
    status=1
fi
exit $status
