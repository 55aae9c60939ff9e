#!/usr/bin/env bash
# The AMG comparison of bench/README.md: sprout's own AMG, PETSc's GAMG and
# hypre's BoomerAMG on the first elastic solve of the fig06b sphere, at
# sphere resolutions RES (11: 13,167 vertices; 22: 97,065), nu = 0.3 and
# 0.45; then GAMG on 2 MPI ranks at the largest. One thread per process
# (OMP_NUM_THREADS=1), REPS fresh setups per configuration, medians.
# usage: bench/amg_compare.sh [BUILD_PETSC [RES:REPS ...]]   (default 11:3 22:1)
#   (BUILD_PETSC: a build with -DSPROUT_PETSC=ON, default build-petsc)
# Environment: AMG_METHODS (default "sprout gamg hypre"; BoomerAMG's solve
# at 10^6 vertices would take hours), AMG_CSV (default
# bench/results/amg_compare.csv), AMG_RANKS2_RES (the resolution of the
# 2-rank runs, default the largest; 0: none. Each rank holds the whole
# model: at 10^6 vertices 12.2 GB per rank, the most a 24 GB machine holds).
# Writes AMG_CSV and prints it as a markdown table.
set -euo pipefail
cd "$(dirname "$0")/.."
B=${1:-build-petsc}
shift $(( $# >= 1 ? 1 : 0 ))
SPECS=("$@")
[ ${#SPECS[@]} -gt 0 ] || SPECS=(11:3 22:1)
export OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1
# a portable build (SPROUT_NATIVE=OFF) measures another program: say so
if grep -q '^SPROUT_NATIVE:BOOL=OFF' "$B/CMakeCache.txt" 2>/dev/null; then
  echo "amg_compare.sh: $B is a portable build (SPROUT_NATIVE=OFF); the comparison in" \
    "bench/README.md is of a build for this machine (make test-petsc)" >&2
fi
csv=${AMG_CSV:-bench/results/amg_compare.csv}
read -r -a METHODS <<< "${AMG_METHODS:-sprout gamg hypre}"
echo "method,ranks,resolution,vertices,nu,setup_s,iterations,solve_s,solver_mib,peak_mib" > "$csv"
for spec in "${SPECS[@]}"; do
  r=${spec%%:*} REPS=${spec##*:}
  for nu in 0.3 0.45; do
    for m in "${METHODS[@]}"; do
      "$B/sprout" script bench/amg_compare.lua "$r" "$nu" "$m" "$REPS" | tee -a "$csv"
    done
  done
done
last=${AMG_RANKS2_RES:-$r}
for nu in 0.3 0.45; do
  [ "$last" != 0 ] || break
  mpirun --allow-run-as-root --oversubscribe -n 2 "$B/sprout" script bench/amg_compare.lua "$last" "$nu" gamg "$REPS" 2 |
    tee -a "$csv"
done
echo
echo "| vertices | nu | method | ranks | setup | CG iterations | solve | peak RSS (rank 0) |"
echo "|---:|---:|---|---:|---:|---:|---:|---:|"
tail -n +2 "$csv" | while IFS=, read -r m np res nv nu setup its solve smib peak; do
  printf "| %s | %s | %s | %s | %.3f s | %s | %.3f s | %s MiB |\n" "$nv" "$nu" "$m" "$np" "$setup" "$its" "$solve" "$peak"
done
