#!/usr/bin/env bash
# A run that fills its disk: the stage or state being written fails with
# the file and "No space left", nothing half-written stays (no *.tmp, the
# .pvd lists only complete stages), and once there is room again `--resume`
# gives the uninterrupted run's series byte for byte. The small disk is a
# tmpfs of 3 MiB, so this needs root (as CI has); without it the test is
# reported as skipped (exit 77), never as passed.
# usage: full_disk.sh SPROUT
set -u
SPROUT=$1
W=$(mktemp -d)
FS=$W/fs
cleanup() { umount "$FS" 2>/dev/null; rm -rf "$W"; }
trap cleanup EXIT
cd "$W" || exit 1
mkdir -p "$FS"
if [ "$(id -u)" != 0 ] || ! mount -t tmpfs -o size=3m tmpfs "$FS" 2>/dev/null; then
  echo "skipped: mounting a small tmpfs needs root"; exit 77
fi
cat > grow.lua <<'EOM'
local sprout = require "sprout"
local m = sprout.sphere { radius = 1, resolution = 4 }
m:add_field("GF"); m:diffusion("GF", 0.2); m:plus_org("GF", m:cap({ 0, 0, 1 }, 0.3))
return { mesh = m, options = { dt = 0.05, steps = 12 },
  interaction = function(m)
    local X, Y, Z = m:coords(); local G, KP, KR = m:field("GF"), m:field("KPAR"), m:field("KPER")
    for i = 1, #X do KP[i] = 0.5 + G[i]; KR[i] = 0.2 * Z[i] ^ 2 end
  end }
EOM
fails=0
"$SPROUT" run grow.lua -o ref > ref.log 2>&1 || { echo "FAIL the reference run"; cat ref.log; exit 1; }
"$SPROUT" run grow.lua -o "$FS/out" > full.log 2>&1
rc=$?
if [ $rc -ne 0 ] && grep -q "No space left" full.log; then
  echo "ok   full disk refused: $(grep -m1 'No space left' full.log)"
else
  echo "FAIL the run on the full disk: rc $rc"; tail -3 full.log; fails=$((fails+1))
fi
if ls "$FS/out" | grep -q '\.tmp$'; then echo "FAIL a .tmp file was left"; fails=$((fails+1)); fi
listed=$(grep -o 'file="[^"]*"' "$FS/out/grow.pvd" | sed 's/file="//; s/"//')
bad=0; for f in $listed; do cmp -s "$FS/out/$f" "ref/$f" || bad=$((bad+1)); done
if [ -n "$listed" ] && [ $bad -eq 0 ]; then echo "ok   the .pvd lists $(echo $listed | wc -w) complete stages, each the reference's"
else echo "FAIL the .pvd after the full disk: $bad of its stages differ"; fails=$((fails+1)); fi
mount -o remount,size=64m "$FS"
"$SPROUT" run grow.lua -o "$FS/out" --resume > resume.log 2>&1 || { echo "FAIL resume"; tail -3 resume.log; fails=$((fails+1)); }
n=0; bad=0
for f in ref/grow-*.vtu ref/grow.pvd; do n=$((n+1)); cmp -s "$f" "$FS/out/${f#ref/}" || bad=$((bad+1)); done
if [ $bad -eq 0 ]; then echo "ok   resumed with room again: $n files identical to the uninterrupted run's"
else echo "FAIL after resuming, $bad of $n files differ"; fails=$((fails+1)); fi
echo "$((4 - fails)) passed, $fails failed"
[ $fails -eq 0 ]
