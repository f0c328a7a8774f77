#!/usr/bin/env bash
# The console's figures: CPU use of the whole process while tracking (utime + stime from
# /proc/PID/stat over 10 s) and the engine's timing with the UI running (from the log).
# Runs the release binary in a detached tmux server of its own, 160x48.
# Usage: scripts/console-figures.sh [SECONDS] (default 10)
set -euo pipefail
cd "$(dirname "$0")/.."
secs=${1:-10}
bin=${CARGO_TARGET_DIR:-target}/release/saac
[ -x "$bin" ] || { echo "build first: cargo build --release" >&2; exit 2; }
dir=$(mktemp -d)
sock=saac-figures-$$
log=$dir/run.mcap
t() { tmux -L "$sock" -f /dev/null "$@"; }
trap 't kill-server 2>/dev/null || true; rm -rf "$dir"' EXIT
wait_for() { # TEXT TIMEOUT_S
    for _ in $(seq $(( $2 * 10 ))); do
        t capture-pane -p -t s | grep -qF "$1" && return 0
        sleep 0.1
    done
    echo "never saw: $1" >&2; t capture-pane -p -t s >&2; exit 1
}
t new-session -d -s s -x 160 -y 48 "exec $bin --profile profiles/spring-plate.toml --log $log"
wait_for "not started" 20
pid=$(t display-message -p -t s '#{pane_pid}')
t send-keys -t s s
wait_for TRACKING 40
sleep 1
tck=$(getconf CLK_TCK)
ticks() { awk '{print $14 + $15}' "/proc/$pid/stat"; }
a=$(ticks); t0=$(date +%s.%N)
sleep "$secs"
b=$(ticks); t1=$(date +%s.%N)
t capture-pane -p -t s > "$dir/screen.txt"
awk -v a="$a" -v b="$b" -v t0="$t0" -v t1="$t1" -v hz="$tck" \
    'BEGIN { printf "cpu while tracking: %.1f %% of one core (%d ticks in %.1f s, CLK_TCK %d)\n", 100 * (b - a) / hz / (t1 - t0), b - a, t1 - t0, hz }'
t send-keys -t s q
wait_for "Retract to the safe height and quit?" 10
t send-keys -t s y
for _ in $(seq 300); do [ -e "/proc/$pid" ] || break; sleep 0.1; done
echo "engine timing with the UI running (saac report --json):"
"$bin" report "$log" --json | python3 -c 'import json,sys; r=json.load(sys.stdin); print(json.dumps({k: r[k] for k in ("duration_s", "cycles", "timing", "warnings")}, indent=1))'
