#!/usr/bin/env bash
# One sitting of the Panda study (study/panda/design.md): its three tune files
# for the seeds given, at once, on a local Dask scheduler with single-thread
# workers on 127.0.0.1, so the two cores stay busy while the slow peer arms
# run.  Every minute, and once more at the end, the CPU seconds (user + system)
# of the scheduler, the workers and the three tune commands are appended to
# OUT/cpu.log; a sitting that is stopped keeps what it measured, and the same
# command resumes it (each arm loses at most the generation in flight).
#
#   bash study/panda/sitting.sh SEEDS OUT [WORKERS]
#   bash study/panda/sitting.sh 0 runs/panda        # the first sitting: seed 0
#
# OUT/cpu.log: one line per reading, "UTC-time elapsed-s cpu-s" with cpu-s the
# sum over the live processes of this sitting; a resumed sitting starts a new
# block (a line "# start ...").  The sitting's CPU is the sum of each block's
# last reading.
set -euo pipefail
seeds=${1:?usage: sitting.sh SEEDS OUT [WORKERS]}
out=${2:?usage: sitting.sh SEEDS OUT [WORKERS]}
workers=${3:-2}
port=${AFSTIK_SITTING_PORT:-8786}
here=$(cd "$(dirname "$0")" && pwd)
mkdir -p "$out"
tick=$(getconf CLK_TCK)
pids=()

declare -A seen  # the last CPU ticks read of each process, kept after it exits
log_cpu() {  # append "UTC-time elapsed-s cpu-s"; utime + stime are fields 14 and 15
    local p f total=0
    for p in "${pids[@]}"; do
        if [ -r "/proc/$p/stat" ]; then
            f=($(sed 's/^.*) //' "/proc/$p/stat"))
            seen[$p]=$((f[11] + f[12]))
        fi
        total=$((total + ${seen[$p]:-0}))
    done
    awk -v now="$(date -u +%FT%TZ)" -v t=$(($(date +%s) - start)) -v c="$total" -v k="$tick" \
        'BEGIN { printf "%s %d %.1f\n", now, t, c / k }' >> "$out/cpu.log"
}

start=$(date +%s)
echo "# start $(date -u +%FT%TZ) seeds $seeds workers $workers $(git -C "$here" rev-parse --short HEAD)" >> "$out/cpu.log"
dask scheduler --host 127.0.0.1 --port "$port" --no-dashboard > "$out/scheduler.log" 2>&1 &
pids+=($!)
sleep 5
for i in $(seq "$workers"); do
    dask worker "tcp://127.0.0.1:$port" --nthreads 1 --no-nanny --memory-limit 0 \
        --name "w$i" > "$out/worker$i.log" 2>&1 &
    pids+=($!)
done
sleep 5
tunes=()
for group in low fuzzy filtered; do
    afstik tune --config "$here/tune-$group.toml" --seeds "$seeds" --out "$out/panda-$group" \
        --scheduler "tcp://127.0.0.1:$port" --quiet > "$out/tune-$group.log" 2>&1 &
    pids+=($!)
    tunes+=($!)
done
trap 'log_cpu; kill "${pids[@]}" 2>/dev/null || true' EXIT
status=0
while :; do
    alive=0
    for p in "${tunes[@]}"; do kill -0 "$p" 2>/dev/null && alive=1; done
    [ "$alive" = 0 ] && break
    log_cpu
    sleep 60
done
for p in "${tunes[@]}"; do wait "$p" || status=$?; done
log_cpu
echo "# end $(date -u +%FT%TZ) status $status" >> "$out/cpu.log"
exit "$status"
