#!/usr/bin/env bash
# Side-by-side step timing of several builds (bench/README.md section 1):
# N rounds, each running bench/step_bench.lua phases once per build in turn, so
# that the machine's bursts of load fall on every build alike; prints, per
# build, the median and the minimum over the rounds of each phase's
# per-step median.
# usage: bench/compare_builds.sh N RESOLUTION STEPS BUILD...
#   e.g. bench/compare_builds.sh 8 11 12 /tmp/old/build build
set -euo pipefail
cd "$(dirname "$0")/.."
[ $# -ge 4 ] || { sed -n 2,8p "$0"; exit 2; }
N=$1 R=$2 S=$3
shift 3
out=$(mktemp)
trap 'rm -f "$out"' EXIT
for _ in $(seq "$N"); do
  for b in "$@"; do
    echo "$b $("$b/sprout" script bench/step_bench.lua phases "$R" "$S")" >>"$out"
  done
done
for b in "$@"; do
  awk -v b="$b" '
    $1 != b { next }
    { n++; for (i = 2; i <= NF; i += 2) { name[i] = $i; v[i, n] = $(i + 1) } last = NF }
    function med(i,   k, j, t, a) { for (k = 1; k <= n; k++) a[k] = v[i, k]
      for (k = 2; k <= n; k++) { t = a[k]; for (j = k - 1; j >= 1 && a[j] > t; j--) a[j + 1] = a[j]; a[j + 1] = t }
      return n % 2 ? a[(n + 1) / 2] : (a[n / 2] + a[n / 2 + 1]) / 2 }
    function mn(i,   k, m) { m = v[i, 1]; for (k = 2; k <= n; k++) if (v[i, k] < m) m = v[i, k]; return m }
    END { printf "%s (%d rounds) median:", b, n; for (i = 2; i <= last; i += 2) printf " %s %.4f", name[i], med(i); printf "\n"
          printf "%s (%d rounds) min:   ", b, n; for (i = 2; i <= last; i += 2) printf " %s %.4f", name[i], mn(i); printf "\n" }' "$out"
done
