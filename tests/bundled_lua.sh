#!/usr/bin/env bash
# A build that ignores the system Lua: configure with -DSPROUT_BUNDLED_LUA=ON,
# build the CLI (linked with third_party/lua-5.4.4, not liblua5.4), run a
# model and a script with it.
# usage: bundled_lua.sh SOURCE_DIR WORK_DIR
set -u
SRC=$1; W=$2
rm -rf "$W"; mkdir -p "$W"; cd "$W" || exit 1
fails=0
if ! { cmake -S "$SRC" -B b -DSPROUT_BUNDLED_LUA=ON -DSPROUT_TESTS=OFF && cmake --build b -j2 --target sprout_cli; } > build.log 2>&1; then
  tail -30 build.log; echo "0 passed, 1 failed"; exit 1
fi
if ldd b/sprout | grep -q liblua; then echo "FAIL the CLI links the system's liblua"; fails=$((fails+1)); else echo "ok   the CLI does not link liblua5.4"; fi
echo 'assert(_VERSION == "Lua 5.4"); local m = sprout.cube{divisions = 2}; m:step(function(m) m:growth(1, 1, 1) end); print("bundled", _VERSION, m:nvertices())' > s.lua
if b/sprout script s.lua | grep -q "bundled	Lua 5.4	27"; then echo "ok   script under the bundled Lua"; else echo "FAIL script"; fails=$((fails+1)); fi
if b/sprout run "$SRC/models/fig06a_sphere_uniform.lua" -o o --steps 2 > run.log 2>&1 && [ -f o/fig06a_sphere_uniform-000002.vtu ]; then
  echo "ok   a model runs"; else echo "FAIL model run"; tail run.log; fails=$((fails+1)); fi
echo "$((3 - fails)) passed, $fails failed"
[ $fails -eq 0 ]
