#!/usr/bin/env bash
# Results do not depend on thread settings: a refined model that crosses
# from the Cholesky path into AMG with a diffusing polariser, and a
# diffusing morphogen on a 5,437-vertex sphere, and a sphere of 112,920
# elements (the assembly's blocks of chunks), each run under every
# combination of OMP_NUM_THREADS and OPENBLAS_NUM_THREADS in {1, 2, 4}
# (and with option threads fixed at 1 and 2 under the machine's defaults),
# from an environment with neither set: every .vtu of every run must be
# byte-identical to the first run's.
# usage: thread_determinism.sh SPROUT WORKDIR
set -u
SPROUT=$1; W=$2
rm -rf "$W"; mkdir -p "$W"; cd "$W" || exit 1
cat > refined.lua <<'EOM'
local sprout = require "sprout"
local m = sprout.sphere { radius = 1, resolution = 4 }
m:diffusion("POL", 1)
m:plus_org("POL", m:cap({ 0, 0, 1 }, 0.3))
m:minus_org("POL", m:cap({ 0, 0, -1 }, 0.3))
return { mesh = m, options = { dt = 0.1, steps = 11, refine = 1, refine_length = 0.35 },
  interaction = function(m)
    local X = m:coords(); local KP, KR = m:field("KPAR"), m:field("KPER")
    for i = 1, #X do KP[i] = 0.8; KR[i] = 0.1 + 0.2 * X[i] ^ 2 end
  end }
EOM
cat > diffusing.lua <<'EOM'
local sprout = require "sprout"
local m = sprout.sphere { radius = 1, resolution = 7 }
m:add_field("GF"); m:diffusion("GF", 0.1); m:decay("GF", 0.5)
m:plus_org("GF", m:cap({ 0, 0, 1 }, 0.3))
return { mesh = m, options = { dt = 0.1, steps = 3 },
  interaction = function(m)
    local X, Y, Z = m:coords(); local G = m:field("GF")
    local KP, KR = m:field("KPAR"), m:field("KPER")
    for i = 1, #X do KP[i] = 0.2 + X[i] ^ 2 + G[i]; KR[i] = 0.1 * Z[i] ^ 2 end
  end }
EOM
# more than 65,536 elements: the assembly takes its chunks in blocks
cat > blocked.lua <<'EOM'
local sprout = require "sprout"
local m = sprout.sphere { radius = 1, resolution = 13 }
assert(m:nelements() > 65536, "too few elements for two blocks of chunks")
return { mesh = m, options = { dt = 0.1, steps = 2 },
  interaction = function(m)
    local X, Y, Z = m:coords(); local KP, KR = m:field("KPAR"), m:field("KPER")
    for i = 1, #X do KP[i] = 0.5 + X[i] ^ 2; KR[i] = 0.1 + 0.3 * Y[i] * Z[i] end
  end }
EOM
clean_env() { env -u OMP_NUM_THREADS -u OPENBLAS_NUM_THREADS -u GOTO_NUM_THREADS -u OMP_WAIT_POLICY \
                  -u GOMP_SPINCOUNT "$@"; }
fails=0; runs=0
for model in refined diffusing blocked; do
  ref=""
  for omp in 1 2 4; do
    for blas in 1 2 4 default; do
      d=$model-$omp-$blas; set_blas=(OPENBLAS_NUM_THREADS=$blas); [ $blas = default ] && set_blas=()
      [ $blas = default ] && [ $omp != 2 ] && continue
      clean_env OMP_NUM_THREADS=$omp "${set_blas[@]}" "$SPROUT" run $model.lua -o $d > $d.log 2>&1 \
        || { echo "FAIL $d: the run failed"; cat $d.log; fails=$((fails+1)); continue; }
      runs=$((runs+1))
      if [ -z "$ref" ]; then ref=$d; n=$(ls $ref/*.vtu | wc -l); continue; fi
      bad=0; for f in $ref/*.vtu; do cmp -s "$f" "$d/${f##*/}" || bad=$((bad+1)); done
      [ "$(ls $d/*.vtu | wc -l)" = "$n" ] || bad=$((bad+1))
      if [ $bad -ne 0 ]; then echo "FAIL $model: OMP $omp, OpenBLAS $blas: $bad of $n stages differ from $ref"; fails=$((fails+1))
      else echo "ok   $model: OMP $omp, OpenBLAS $blas: $n stages identical to $ref"; fi
    done
  done
  for t in 1 2; do
    d=$model-opt$t
    clean_env "$SPROUT" run $model.lua -o $d --set threads=$t > $d.log 2>&1 || { echo "FAIL $d run"; cat $d.log; fails=$((fails+1)); continue; }
    bad=0; for f in $ref/*.vtu; do cmp -s "$f" "$d/${f##*/}" || bad=$((bad+1)); done
    if [ $bad -ne 0 ]; then echo "FAIL $model: option threads=$t: $bad stages differ"; fails=$((fails+1))
    else echo "ok   $model: option threads=$t identical"; fi
  done
done
# the refined run must really have crossed into the AMG path and refined
grep -q "verts=2[0-9][0-9][0-9]\|verts=[3-9][0-9][0-9][0-9]" refined-1-1.log || { echo "FAIL refined model stayed below 2,000 vertices"; fails=$((fails+1)); }
echo "$((runs - fails > 0 ? runs : 0)) runs; $fails failed"
[ $fails -eq 0 ]
