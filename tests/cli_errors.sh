#!/usr/bin/env bash
# Bad input through the sprout executable: each case must exit non-zero,
# print a message that names the file (and line, element or vertex), not
# crash, and leave nothing half-written. Also: two runs are bit-identical.
# Also: an interrupted run leaves a valid series, the REPL evaluates, and a
# stock lua5.4 can `require "sprout"`.
# usage: cli_errors.sh SPROUT SOURCE_DIR [LUA_MODULE_DIR [PRELOAD]]
# (PRELOAD: the ASan runtime, when the module is built with sanitizers)
set -u
SPROUT=$1
SRC=$2
MODDIR=${3:-}
PRELOAD=${4:-}
W=$(mktemp -d)
trap 'rm -rf "$W"' EXIT
cd "$W"
fails=0
pass=0

# expect_fail NAME PATTERN CMD... : CMD exits 1 (not a crash) and stderr matches PATTERN
expect_fail() {
  local name=$1 pat=$2; shift 2
  "$@" >"$name.out" 2>"$name.err"
  local rc=$?
  if [ "$rc" -eq 0 ] || [ "$rc" -ge 128 ]; then
    echo "FAIL $name: exit code $rc (want a clean non-zero exit)"; cat "$name.err"; fails=$((fails+1)); return
  fi
  if ! grep -Eq -- "$pat" "$name.err"; then
    echo "FAIL $name: stderr does not match /$pat/:"; cat "$name.err"; fails=$((fails+1)); return
  fi
  echo "ok   $name: $(head -n1 "$name.err")"
  pass=$((pass+1))
}

model() { # model NAME BODY: a model loading mesh expression BODY
  cat > "$1.lua" <<EOM
local sprout = require "sprout"
$2
EOM
}

expect_fail missing_model 'nope\.lua' "$SPROUT" run nope.lua

# .msh files: good header, then broken in different ways
cat > good.msh <<'EOM'
$MeshFormat
2.2 0 8
$EndMeshFormat
$Nodes
4
1 0 0 0
2 1 0 0
3 0 1 0
4 0 0 1
$EndNodes
$Elements
1
1 4 2 1 1 1 2 3 4
$EndElements
EOM
head -n 12 good.msh > truncated.msh
sed 's/^3 0 1 0$/3 0 1x 0/' good.msh > garbled.msh
sed 's/^1 4 2 1 1 1 2 3 4$/1 4 2 1 1 2 1 3 4/' good.msh > inverted.msh
for k in missing truncated garbled inverted; do
  model "load_$k" "return { mesh = sprout.load_msh('$k.msh') }"
done
expect_fail msh_missing 'missing\.msh.*(No such file|cannot open)' "$SPROUT" run load_missing.lua -o o1
expect_fail msh_truncated 'truncated\.msh:[0-9]+:' "$SPROUT" run load_truncated.lua -o o1
expect_fail msh_garbled 'garbled\.msh:8: expected a number' "$SPROUT" run load_garbled.lua -o o1
expect_fail msh_inverted 'inverted\.msh:[0-9]+: tetrahedron.*(negative|inverted)' "$SPROUT" run load_inverted.lua -o o1

printf 'local sprout = require "sprout"\nreturn { mesh = sprout.cube{divisions = 2}, \n  options = { dt = 0.1 ,, } }\n' > syntax.lua
expect_fail lua_syntax 'syntax\.lua:3:' "$SPROUT" run syntax.lua -o o2

cat > runtime.lua <<'EOM'
local sprout = require "sprout"
return {
  mesh = sprout.cube { divisions = 2 },
  options = { dt = 0.1, steps = 5 },
  interaction = function(m, t, dt, step)
    m:field("KPAR"):fill(1)
    if step == 3 then error("boom at step " .. step) end
  end,
}
EOM
expect_fail lua_runtime '^sprout: step 3: interaction function failed: runtime\.lua:7: boom' "$SPROUT" run runtime.lua -o o3
# the stages written before the failure stay intact and indexed
if [ -f o3/runtime-000000.vtu ] && [ -f o3/runtime-000002.vtu ] && [ ! -f o3/runtime-000003.vtu ] \
   && [ "$(grep -c '<DataSet' o3/runtime.pvd)" -eq 3 ] && ! ls o3 | grep -q '\.tmp$' \
   && tail -n 2 o3/runtime-000002.vtu | grep -q '</VTKFile>' && grep -q 'traceback' lua_runtime.err; then
  echo "ok   lua_runtime_stages: stages 0-2 intact, .pvd lists 3, traceback shown"; pass=$((pass+1))
else
  echo "FAIL lua_runtime_stages"; ls -la o3; cat o3/runtime.pvd; fails=$((fails+1))
fi

model unknown_opt "return { mesh = sprout.cube{divisions = 2}, options = { dt = 0.1, no_such_opt = 3 } }"
expect_fail unknown_option "unknown_opt\.lua: unknown option 'no_such_opt'" "$SPROUT" run unknown_opt.lua -o o4
model plain "return { mesh = sprout.cube{divisions = 2}, options = { steps = 1 } }"
expect_fail unknown_set "--set: unknown option 'bogus'" "$SPROUT" run plain.lua -o o4 --set bogus=1
# a stage written after steps that kept no per-element outputs reads back
# without them: drawing one is an error naming the option, not zeros
model grow1 "return { mesh = sprout.cube{divisions = 2}, options = { steps = 1 }, interaction = function(m) m:growth(1, 1, 1) end }"
"$SPROUT" run grow1.lua -o o5 --set element_outputs=none > /dev/null 2>&1
expect_fail render_dropped "resultant_growth' was not kept: .*element_outputs = none" \
  "$SPROUT" render o5/grow1-000001.vtu -o o5/x.png --field resultant_growth
model unknown_key "return { mesh = sprout.cube{divisions = 2}, interation = function() end }"
expect_fail unknown_model_key "unknown model key 'interation'" "$SPROUT" run unknown_key.lua -o o4

model nu_half "return { mesh = sprout.cube{divisions = 2}, options = { poisson = 0.5 } }"
expect_fail poisson_half 'poisson.*0\.5' "$SPROUT" run nu_half.lua -o o5
expect_fail poisson_set 'poisson' "$SPROUT" run plain.lua -o o5 --set poisson=0.7

cat > nan.lua <<'EOM'
local sprout = require "sprout"
return {
  mesh = sprout.cube { divisions = 2 },
  options = { dt = 0.1, steps = 2 },
  interaction = function(m, t, dt, step)
    local k = m:field("KPAR")
    k:fill(1)
    k[7] = 0 / 0
  end,
}
EOM
expect_fail nan_morphogen 'step 1: morphogen KPAR is -?nan at vertex 6 \(Lua index 7\)' "$SPROUT" run nan.lua -o o6
if [ "$(grep -c '<DataSet' o6/nan.pvd)" -eq 1 ] && ! ls o6 | grep -q '\.tmp$'; then
  echo "ok   nan_stages: only the initial stage, nothing half-written"; pass=$((pass+1))
else
  echo "FAIL nan_stages"; fails=$((fails+1))
fi
model bad_field "return { mesh = sprout.cube{divisions = 2}, options = {steps = 1}, interaction = function(m) m:field('KPARR'):fill(1) end }"
expect_fail unknown_morphogen "bad_field\.lua:2:.*unknown morphogen 'KPARR'" "$SPROUT" run bad_field.lua -o o7

# determinism: the same model twice gives bit-identical output
"$SPROUT" run "$SRC/models/fig06a_sphere_uniform.lua" -o d1 --steps 2 >/dev/null 2>&1 &&
"$SPROUT" run "$SRC/models/fig06a_sphere_uniform.lua" -o d2 --steps 2 >/dev/null 2>&1
if [ $? -eq 0 ] && cmp -s d1/fig06a_sphere_uniform-000002.vtu d2/fig06a_sphere_uniform-000002.vtu \
   && cmp -s d1/fig06a_sphere_uniform.pvd d2/fig06a_sphere_uniform.pvd; then
  echo "ok   determinism: two runs bit-identical"; pass=$((pass+1))
else
  echo "FAIL determinism"; fails=$((fails+1))
fi

# (independence of thread settings: tests/thread_determinism.sh)

# Ctrl-C: the run stops at the next step boundary, the process ends as
# killed by SIGINT (status 130, so that a shell loop around it stops too),
# and the series on disk is complete and valid
cat > long.lua <<'EOM'
local sprout = require "sprout"
return {
  mesh = sprout.sphere { resolution = 5 },
  options = { dt = 0.01, steps = 100000 },
  interaction = function(m) m:growth(0.1, 0.1, 0.1) end,
}
EOM
"$SPROUT" run long.lua -o o8 > long.out 2> long.err &
pid=$!
for i in $(seq 1 100); do [ -f o8/long-000002.vtu ] && break; sleep 0.1; done
kill -INT $pid
wait $pid
rc=$?
if [ $rc -eq 130 ] && grep -Eq "interrupted (after|at|before) step" long.err && ! ls o8 | grep -q '\.tmp$' \
   && tail -n 1 o8/long.pvd | grep -q '</VTKFile>' && [ "$(grep -c '<DataSet' o8/long.pvd)" -eq "$(ls o8/*.vtu | wc -l)" ]; then
  echo "ok   interrupt: $(head -n1 long.err); $(ls o8/*.vtu | wc -l) stages, all indexed"; pass=$((pass+1))
else
  echo "FAIL interrupt (rc $rc)"; cat long.err; ls o8; fails=$((fails+1))
fi

# `sprout run` sandboxes the model unless --trusted; the limits are options
H=$SRC/tests/lua/hostile
expect_fail sandbox_os "os_execute\.lua:3: attempt to index a nil value \(global 'os'\)" "$SPROUT" run "$H/os_execute.lua" -o sb1
if "$SPROUT" run "$H/os_execute.lua" -o sb2 --trusted --steps 1 > sb2.out 2>&1; then
  echo "ok   trusted: os_execute.lua runs with --trusted"; pass=$((pass+1))
else
  echo "FAIL trusted: os_execute.lua with --trusted"; cat sb2.out; fails=$((fails+1))
fi
expect_fail instruction_limit '^sprout: step 2: interaction function exceeded the instruction limit of 1000000 \(option lua_instruction_limit\)' \
  "$SPROUT" run "$H/loop.lua" -o sb3 --set lua_instruction_limit=1e6
expect_fail bad_limit "--set: option lua_memory_mib: want a number >= 0, got 'lots'" "$SPROUT" run plain.lua -o sb4 --set lua_memory_mib=lots
if "$SPROUT" options | grep -q '^lua_instruction_limit  *1000000000 ' && "$SPROUT" options | grep -q '^lua_memory_mib  *2048 '; then
  echo "ok   options: lists the Lua limits"; pass=$((pass+1))
else
  echo "FAIL options: the Lua limits are not listed"; "$SPROUT" options; fails=$((fails+1))
fi

# the REPL: expressions print, multi-line chunks continue
printf '1 + 1\nlocal m = sprout.cube{divisions = 2}\nfor i = 1, 2 do\n  print("line", i)\nend\nreturn sprout.cube{divisions = 2}:nvertices()\n' | "$SPROUT" > repl.out 2>&1
if grep -qE '(^|> )2$' repl.out && grep -q 'line	2' repl.out && grep -qE '(^|> )27$' repl.out; then
  echo "ok   repl: expressions, multi-line input"; pass=$((pass+1))
else
  echo "FAIL repl"; cat repl.out; fails=$((fails+1))
fi

# a stock interpreter can load the module
if [ -n "$MODDIR" ] && command -v lua5.4 >/dev/null; then
  if LD_PRELOAD="$PRELOAD" ASAN_OPTIONS=detect_leaks=0 LUA_CPATH="$MODDIR/?.so" lua5.4 -e 'local s = require "sprout"; local m = s.cube{divisions = 2}; s.options{steps = 1}; m:step(function(m) m:growth(1, 1, 1) end); assert(m:stepnum() == 1); print("stock lua ok", s.version)' > stock.out 2>&1; then
    echo "ok   stock lua5.4: $(cat stock.out)"; pass=$((pass+1))
  else
    echo "FAIL stock lua5.4"; cat stock.out; fails=$((fails+1))
  fi
fi

echo "$pass passed, $fails failed"
[ "$fails" -eq 0 ]
