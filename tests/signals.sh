#!/usr/bin/env bash
# SIGTERM and SIGINT through the sprout executable. Each handled signal
# stops the run at its next safe point: the process ends as killed by that
# signal (status 128 + n), the .pvd is valid and lists exactly the .vtu
# files there, each complete, and no temporary file is left, wherever the
# signal lands (in a stage write, a solve, the rule, or before the handlers
# are installed). A rule, or a model's top level, stuck in a Lua loop stops
# at the first Ctrl-C.
# usage: signals.sh SPROUT
set -u
SPROUT=$1
W=$(mktemp -d)
trap 'rm -rf "$W"' EXIT
cd "$W"
fails=0
pass=0

# series_ok DIR NAME: the .pvd (if any) lists exactly the complete .vtu files, no .tmp
series_ok() {
  local d=$1 n=$2
  if ls "$d" 2>/dev/null | grep -q '\.tmp$'; then echo "temporary file left: $(ls "$d" | grep '\.tmp$')"; return 1; fi
  [ -f "$d/$n.pvd" ] || { [ -z "$(ls "$d"/*.vtu 2>/dev/null)" ] && return 0; echo ".vtu without .pvd"; return 1; }
  tail -n 1 "$d/$n.pvd" | grep -q '</VTKFile>' || { echo "incomplete .pvd"; return 1; }
  local listed files
  listed=$(grep -o 'file="[^"]*"' "$d/$n.pvd" | sed 's/file="//; s/"$//' | sort)
  files=$(cd "$d" && ls *.vtu | sort)
  [ "$listed" = "$files" ] || { echo ".pvd lists [$listed], directory has [$files]"; return 1; }
  for f in $files; do
    tail -c 200 "$d/$f" | grep -q '</VTKFile>' || { echo "$f incomplete"; return 1; }
  done
  return 0
}

# large ascii stages every step, so that signals often land in a write
cat > big.lua <<'EOM'
local sprout = require "sprout"
return {
  mesh = sprout.cube { divisions = 8 },
  options = { dt = 0.001, steps = 100000, output_format = "ascii" },
  interaction = function(m) m:growth(0.1, 0.1, 0.1) end,
}
EOM
RANDOM=12345 # the same kill times on every run of the test
for i in $(seq 1 12); do
  "$SPROUT" run big.lua -o "t$i" > "t$i.out" 2> "t$i.err" &
  pid=$!
  # 0.05 to 1.2 s after the start (startup, the first solve, writes), then one to three signals 20 ms apart
  sleep "$(printf '0.%03d' $((50 + RANDOM % 950)))"
  [ $((RANDOM % 4)) -eq 0 ] && sleep 0.2
  for k in $(seq 1 $((1 + RANDOM % 3))); do kill -TERM $pid 2>/dev/null; sleep 0.02; done
  wait $pid
  rc=$?
  why=$(series_ok "t$i" big)
  if [ $rc -eq 143 ] && [ -z "$why" ]; then
    pass=$((pass+1))
    echo "ok   sigterm $i: $(ls t$i 2>/dev/null | grep -c '\.vtu$') stages; $(head -n1 t$i.err)"
  else
    echo "FAIL sigterm $i: status $rc (want 143); $why"; cat "t$i.err"; ls -la "t$i"; fails=$((fails+1))
  fi
done

# a rule stuck in a loop after stage 1: the first SIGINT stops it
cat > stuck.lua <<'EOM'
local sprout = require "sprout"
return {
  mesh = sprout.cube { divisions = 4 },
  options = { dt = 0.01, steps = 10 },
  interaction = function(m, t, dt, step)
    m:growth(0.1, 0.1, 0.1)
    if step == 2 then while true do end end
  end,
}
EOM
"$SPROUT" run stuck.lua -o s --set lua_instruction_limit=0 > s.out 2> s.err &
pid=$!
for i in $(seq 1 100); do [ -f s/stuck-000001.vtu ] && break; sleep 0.1; done
sleep 0.3
kill -INT $pid
for i in $(seq 1 100); do kill -0 $pid 2>/dev/null || break; sleep 0.1; done
if kill -0 $pid 2>/dev/null; then
  kill -KILL $pid; wait $pid
  echo "FAIL stuck rule: still running 10 s after SIGINT"; fails=$((fails+1))
else
  wait $pid
  rc=$?
  why=$(series_ok s stuck)
  if [ $rc -eq 130 ] && [ -z "$why" ] && grep -q '^sprout: interrupted at step 2, in the interaction function' s.err \
     && [ "$(grep -c '<DataSet' s/stuck.pvd)" -eq 2 ]; then
    echo "ok   stuck rule: $(head -n1 s.err); stages 0-1 kept"; pass=$((pass+1))
  else
    echo "FAIL stuck rule: status $rc (want 130); $why"; cat s.err; ls s; fails=$((fails+1))
  fi
fi

# ... and one stuck in its top level, before any run
printf 'local sprout = require "sprout"\nwhile true do end\n' > top.lua
"$SPROUT" run top.lua -o tp --set lua_instruction_limit=0 > tp.out 2> tp.err &
pid=$!
sleep 0.5
kill -INT $pid
for i in $(seq 1 100); do kill -0 $pid 2>/dev/null || break; sleep 0.1; done
if kill -0 $pid 2>/dev/null; then
  kill -KILL $pid; wait $pid
  echo "FAIL stuck top level: still running 10 s after SIGINT"; fails=$((fails+1))
else
  wait $pid
  rc=$?
  if [ $rc -eq 130 ] && grep -q "top\.lua: the model's top level interrupted" tp.err; then
    echo "ok   stuck top level: $(head -n1 tp.err)"; pass=$((pass+1))
  else
    echo "FAIL stuck top level: status $rc (want 130)"; cat tp.err; fails=$((fails+1))
  fi
fi

echo "$pass passed, $fails failed"
[ "$fails" -eq 0 ]
