#!/usr/bin/env bash
# The step under load: bench/step_bench.lua's stale-AMG path (13k-vertex
# sphere, fig06b rule plus a diffusing morphogen, no output) with 0, 1 and 2
# CPU-bound competitor processes, each load run with the default adaptive
# team (option threads = 0), with one thread and with two fixed, in
# interleaved rounds so that the machine's own swings hit every
# configuration alike. Prints the median step per (load, threads) and the
# ratios bench/README.md reports: adaptive / one thread under each load
# (the target is <= 1.25) and one thread / adaptive when idle (the gain
# kept).
# usage: bench/busy_bench.sh [ROUNDS [RESOLUTION [STEPS [BUILD]]]]
set -euo pipefail
cd "$(dirname "$0")/.."
R=${1:-5}; RES=${2:-11}; STEPS=${3:-12}; B=${4:-build}
out=$(mktemp -d)
spin() { # N competitors, each a busy loop bounded to 10 minutes
  for _ in $(seq 1 "$1"); do timeout 600 sh -c 'while :; do :; done' & done
}
stop_spin() { local p; p=$(jobs -p); [ -z "$p" ] || kill $p 2>/dev/null || true; wait 2>/dev/null || true; }
trap stop_spin EXIT
for r in $(seq 1 "$R"); do
  for load in 0 1 2; do
    spin "$load"; sleep 0.5
    for t in 0 1 2; do
      # two fixed threads under two competitors takes minutes a step: cap it
      if [ "$t" = 2 ] && [ "$load" = 2 ]; then continue; fi
      line=$(timeout 300 "$B/sprout" script bench/step_bench.lua phases "$RES" "$STEPS" "$t" || echo "total nan threads 0")
      echo "$line" | awk -v l="$load" -v t="$t" '{for(i=1;i<NF;i++) if($i=="total") tot=$(i+1); else if ($i=="threads") th=$(i+1); print l, t, tot, th}' >> "$out/rows"
    done
    stop_spin
  done
done
awk -v R="$R" '
function median(key,   n, i, j, a, tmp) { n = cnt[key]; for (i = 1; i <= n; i++) a[i] = v[key, i]
  for (i = 1; i <= n; i++) for (j = i + 1; j <= n; j++) if (a[j] < a[i]) { tmp = a[i]; a[i] = a[j]; a[j] = tmp }
  return n % 2 ? a[(n + 1) / 2] : (a[n / 2] + a[n / 2 + 1]) / 2 }
{ k = $1 SUBSEP $2; cnt[k]++; v[k, cnt[k]] = $3; last[k] = $4 }
END {
  printf "median seconds per step over %d interleaved rounds (threads: 0 = adaptive, and the size its last step used)\n", R
  printf "%-12s %-18s %-12s %-12s %-16s\n", "competitors", "adaptive (used)", "1 thread", "2 threads", "adaptive/1"
  for (l = 0; l <= 2; l++) {
    a = median(l SUBSEP 0); o = median(l SUBSEP 1); t = (cnt[l SUBSEP 2] ? sprintf("%.4f", median(l SUBSEP 2)) : "-")
    printf "%-12d %.4f (%d)%8s %-12.4f %-12s %.2f\n", l, a, last[l SUBSEP 0], "", o, t, a / o
  }
  printf "idle: one thread / adaptive = %.2f (the two-thread gain kept)\n", median(0 SUBSEP 1) / median(0 SUBSEP 0)
}' "$out/rows"
rm -rf "$out"
