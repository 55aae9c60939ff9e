#!/bin/bash
# The comparison of starting meshes for fig13b kper's rim and fig13a kper's
# faces in docs/scenes.md ("fig13a and fig13b kper on the 24-fold ball"):
# makes the gmsh meshes (gmsh 4.8.4 needed, unlike the tests and models),
# runs models/meshes/rim_experiment.lua on each, one run at a time, and
# prints one line per run. Each run's last stage is kept in WORK/NAME.
#
# usage (from the repository's root): bash models/meshes/rim_experiments.sh WORK [NAME ...]
#   with NAMEs, only those runs (the names are the first column).
set -euo pipefail
WORK=${1:?usage: rim_experiments.sh WORK [NAME ...]}
shift
ONLY=" $* "
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
SPROUT=${SPROUT:-$ROOT/build/sprout}
MESHES=$ROOT/models/meshes
mkdir -p "$WORK"

msh() { # NAME GEO ARGS...: WORK/NAME.msh, made once
  local name=$1 geo=$2
  shift 2
  [ -s "$WORK/$name.msh" ] || gmsh -3 "$MESHES/$geo" "$@" -o "$WORK/$name.msh" > "$WORK/$name.gmsh.log" 2>&1
}

wanted() { # NAME: 0 if ONLY is empty or names NAME
  [ "$ONLY" = "  " ] || [[ "$ONLY" == *" $1 "* ]]
}

launch() { # NAME PARAMS...: rim_experiment.lua into $WORK/NAME, its .state files removed
  local name=$1 p args=()
  shift
  for p in "$@"; do args+=(--param "$p"); done
  rm -rf "$WORK/$name"
  "$SPROUT" run "$ROOT/models/meshes/rim_experiment.lua" "${args[@]}" -o "$WORK/$name" > "$WORK/$name.log" 2>&1
  find "$WORK/$name" -name '*.state' -delete
}

run() { # NAME PARAMS...: one run of rim_experiment.lua
  local name=$1
  wanted "$name" || return 0
  launch "$@"
  shift
  local out=$WORK/$name
  # keep the last stage only (the pvd still lists them all; the measures read the last)
  ls "$out"/*.vtu | sort | head -n -1 | xargs -r rm -f
  local start qmin
  start=$(grep -m1 '^start:' "$WORK/$name.log" | awk '{print $2}')
  qmin=$(grep -o 'quality min/median=[0-9.]*' "$WORK/$name.log" | cut -d= -f2 | sort -n | head -1)
  printf '%-16s %5s vertices  min quality %s  ' "$name" "$start" "$qmin"
  python3 "$MESHES/rim_harmonics.py" "$out" rim_experiment --summary "$@"
}

series() { # NAME PARAMS...: a run keeping every stage, the rim's waves at each from t = 3
  local name=$1
  wanted "$name" || return 0
  launch "$@"
  echo "$name: rim radius waves / mean radius against t"
  python3 "$MESHES/rim_harmonics.py" "$WORK/$name" rim_experiment --series --from 3
}

msh u0.25 ball_unstructured.geo -setnumber lc 0.25
msh u0.2 ball_unstructured.geo -setnumber lc 0.2
msh u0.15 ball_unstructured.geo -setnumber lc 0.15
msh u0.12 ball_unstructured.geo -setnumber lc 0.12
msh u0.1 ball_unstructured.geo -setnumber lc 0.1
msh u0.15del ball_unstructured.geo -setnumber alg2d 5
msh u0.15hxt ball_unstructured.geo -setnumber alg3d 10
msh u0.15turn ball_unstructured.geo -setnumber turn 1
for s in "8 0.25" "8 0.15" "10 0.15" "12 0.2" "12 0.15" "12 0.12" "16 0.2" "16 0.15" "24 0.2" "24 0.18" "24 0.15"; do
  set -- $s
  msh s$1_$2 ball24_sector.geo -setnumber N $1 -setnumber lc $2
done
for s in "12 0.18" "12 0.15" "24 0.18" "24 0.15"; do
  set -- $s
  msh h$1_$2 ball24_sector.geo -setnumber N $1 -setnumber lc $2 -setnumber half 1
done

# fig13b kper's rule
run lattice
run lattice-z10 rz=10
run lattice-z22.5 rz=22.5
run lattice-z45 rz=45
run lattice-t37 ax=1 ay=2 az=3 ang=37
run lattice-t55 ax=3 ay=-1 az=2 ang=55
run lattice-r4 res=4
run lattice-r5 res=5
for u in u0.25 u0.2 u0.15 u0.12 u0.1 u0.15del u0.15hxt u0.15turn; do run $u msh="$WORK/$u.msh"; done
for s in s8_0.25 s8_0.15 s10_0.15 s12_0.2 s12_0.15 s12_0.12 s16_0.2 s16_0.15 s24_0.2 s24_0.18 s24_0.15; do
  n=${s#s}; run $s msh="$WORK/$s.msh" sectors=${n%_*}
done
for s in h12_0.18 h12_0.15 h24_0.18 h24_0.15; do
  n=${s#h}; run $s msh="$WORK/$s.msh" sectors=${n%_*} mirror=true
done
# fig13a kper's rule
run a-lattice case=a
run a-u0.15hxt case=a msh="$WORK/u0.15hxt.msh"
for s in s12_0.2 s12_0.15 s12_0.12 s16_0.2 s24_0.18 s24_0.15; do
  n=${s#s}; run a-$s case=a msh="$WORK/$s.msh" sectors=${n%_*}
done
for s in h12_0.18 h12_0.15 h24_0.18 h24_0.15; do
  n=${s#h}; run a-$s case=a msh="$WORK/$s.msh" sectors=${n%_*} mirror=true
done
# the waves' growth through the growth phase
series series-lattice
series series-t37 ax=1 ay=2 az=3 ang=37
series series-u0.1 msh="$WORK/u0.1.msh"
