#!/usr/bin/env bash
# How the stale step grows with size, measured so that the machine's swings
# (this one's 10^6-vertex step moves by 1.5x within minutes) fall on both
# sizes alike: the small sphere and the large one alternated, small first
# and last, S L S L ... S, one process per run (bench/size_sweep.lua,
# STEPS steps, the stale step the median of steps 2..STEPS). Each large
# run is compared with the geometric mean of the small runs either side
# of it. Prints each run and then the medians, the ratios and the target
# (1.1x the vertex ratio; the element ratio beside it: a finer sphere has
# more elements per vertex, fewer of its vertices being on the surface);
# appends one line per round to bench/results/linearity.csv.
# usage: bench/linearity.sh [BUILD [ROUNDS [SMALL_RES LARGE_RES [STEPS]]]]
#   defaults: build 3 21 49 4 (85,435 and 1,026,127 vertices)
set -euo pipefail
cd "$(dirname "$0")/.."
B=${1:-build}
ROUNDS=${2:-3}
SMALL=${3:-21}
LARGE=${4:-49}
STEPS=${5:-4}
CSV=${LINEARITY_CSV:-bench/results/linearity.csv}
export OPENBLAS_NUM_THREADS=1 SPROUT_SOURCE_DIR=$PWD
[ -x "$B/sprout" ] || { echo "bench/linearity.sh: no $B/sprout (build it: make build)" >&2; exit 2; }
[ -f "$CSV" ] || echo "date,round,small_vertices,large_vertices,small_before_s,large_s,small_after_s,ratio,vertex_ratio,first_small_s,first_large_s" > "$CSV"

run() { # run RES -> "vertices stale_s first_s elements"
  local out
  out=$("$B/sprout" script bench/size_sweep.lua "$1" "$STEPS")
  echo "$out" | awk '{for (i = 1; i < NF; i++) { if ($i == "vertices") v = $(i+1);
    if ($i == "total_s") t = $(i+1); if ($i == "first_s") f = $(i+1);
    if ($i == "elements") e = $(i+1) } } END { print v, t, f, e }'
}

stamp=$(date -u +%Y-%m-%dT%H:%M:%SZ)
read -r vs s_prev fs es < <(run "$SMALL")
echo "small $vs vertices: stale $s_prev s (first $fs s)"
ratios=() larges=() smalls=("$s_prev")
for k in $(seq 1 "$ROUNDS"); do
  read -r vl l fl el < <(run "$LARGE")
  read -r vs s_next fs es < <(run "$SMALL")
  r=$(awk -v l="$l" -v a="$s_prev" -v b="$s_next" 'BEGIN { printf "%.2f", l / sqrt(a * b) }')
  vr=$(awk -v a="$vl" -v b="$vs" 'BEGIN { printf "%.2f", a / b }')
  er=$(awk -v a="$el" -v b="$es" 'BEGIN { printf "%.2f", a / b }')
  echo "round $k: large $vl vertices stale $l s (first $fl s), small after $s_next s: x$r (vertices x$vr)"
  echo "$stamp,$k,$vs,$vl,$s_prev,$l,$s_next,$r,$vr,$fs,$fl" >> "$CSV"
  ratios+=("$r") larges+=("$l") smalls+=("$s_next")
  s_prev=$s_next
done
median() { printf '%s\n' "$@" | sort -g | awk '{ a[NR] = $1 } END { print (NR % 2) ? a[(NR + 1) / 2] : (a[NR / 2] + a[NR / 2 + 1]) / 2 }'; }
mr=$(median "${ratios[@]}") ml=$(median "${larges[@]}") ms=$(median "${smalls[@]}")
awk -v mr="$mr" -v ml="$ml" -v ms="$ms" -v vr="$vr" -v er="$er" -v n="$ROUNDS" 'BEGIN {
  printf "median over %d rounds: ratio x%.2f; stale step %.3f s (large), %.3f s (small), their ratio x%.2f\n", n, mr, ml, ms, ml / ms
  printf "vertex ratio x%.2f; target (1.1x) x%.2f: %s; element ratio x%.2f\n", vr, 1.1 * vr,
         mr <= 1.1 * vr ? "met" : "not met", er }'
