#!/usr/bin/env bash
# Packaging cannot rot: install the build tree into a temporary prefix, then
# build and run every example from that prefix alone (pkg-config shared and
# static, find_package shared and static), one that adds the source tree
# with add_subdirectory, the installed Lua module under a stock lua5.4 and
# the installed CLI; the installed library exports only sprout_*.
# usage: examples.sh BUILD_DIR SOURCE_DIR WORK_DIR
set -u
B=$1; SRC=$2; W=$3
rm -rf "$W"; mkdir -p "$W"; cd "$W" || exit 1
P=$W/prefix; fails=0; pass=0
ok() { echo "ok   $1"; pass=$((pass+1)); }
bad() { echo "FAIL $1"; [ -f "$2" ] && tail -20 "$2"; fails=$((fails+1)); }
cmake --install "$B" --prefix "$P" > install.log 2>&1 || { bad install install.log; echo "0 passed, 1 failed"; exit 1; }
export PKG_CONFIG_PATH=$P/lib/pkgconfig
host=$SRC/examples/c_host/host.c
if cc "$host" $(pkg-config --cflags --libs sprout) -Wl,-rpath,"$P/lib" -lm -o host_pc > pc.log 2>&1 && ./host_pc >> pc.log 2>&1 \
   && ldd host_pc | grep -q "$P/lib/libsprout.so.0"; then ok "pkg-config (shared, libsprout.so.0)"; else bad "pkg-config shared" pc.log; fi
if cc "$host" $(pkg-config --cflags sprout) "$(pkg-config --variable=libdir sprout)/libsprout.a" \
      $(pkg-config --static --libs sprout) -o host_pcs > pcs.log 2>&1 && ./host_pcs >> pcs.log 2>&1 \
   && ! ldd host_pcs | grep -q libsprout; then ok "pkg-config --static"; else bad "pkg-config static" pcs.log; fi
if cmake -S "$SRC/examples/find_package" -B fp -DCMAKE_PREFIX_PATH="$P" > fp.log 2>&1 && cmake --build fp >> fp.log 2>&1 \
   && fp/host_shared >> fp.log 2>&1 && fp/host_static >> fp.log 2>&1; then ok "find_package(sprout CONFIG): sprout::sprout and sprout::sprout_static"
else bad "find_package" fp.log; fi
if [ -x fp/lua_host ] && fp/lua_host "$SRC/examples/lua_host/model.lua" lh > lh.log 2>&1 && grep -q "the model grew the host's mesh" lh.log \
   && [ -f lh/lua_host-000004.vtu ]; then ok "a C host runs a Lua model on its own mesh (sprout::sprout_lua): $(tail -1 lh.log)"
else bad "lua_host" lh.log; fi
if cmake -S "$SRC/examples/subdirectory" -B sd -DSPROUT_SOURCE="$SRC" > sd.log 2>&1 \
   && cmake --build sd -j2 --target host >> sd.log 2>&1 && sd/host >> sd.log 2>&1; then ok "add_subdirectory"
else bad "add_subdirectory" sd.log; fi
others=$(nm -D --defined-only "$P/lib/libsprout.so.0" | awk '$2 != "A" {print $3}' | grep -vc '^sprout_')
nsym=$(nm -D --defined-only "$P/lib/libsprout.so.0" | grep -c ' sprout_')
if [ "$others" = 0 ] && [ "$nsym" -gt 50 ]; then ok "libsprout.so.0 exports $nsym sprout_* symbols and nothing else"
else bad "exports: $others symbols besides sprout_*" /dev/null; nm -D --defined-only "$P/lib/libsprout.so.0" | grep -v ' sprout_' | head; fi
if LUA_CPATH="$P/lib/lua/5.4/?.so" lua5.4 -e 'local s = require "sprout"; assert(s.sphere{resolution=2}:nvertices() > 0)' > lua.log 2>&1 \
   && [ "$(nm -D --defined-only "$P/lib/lua/5.4/sprout.so" | awk '$2 == "T" {print $3}')" = luaopen_sprout ] \
   && [ "$(readlink -f "$(ldd "$P/lib/lua/5.4/sprout.so" | awk '/libsprout.so.0/ {print $3}')")" = "$(readlink -f "$P/lib/libsprout.so.0")" ]; then ok "Lua module: require from the prefix, one engine (links libsprout.so.0)"
else bad "Lua module" lua.log; fi
if "$P/bin/sprout" run "$P/share/sprout/models/fig06a_sphere_uniform.lua" -o cli --steps 1 > cli.log 2>&1 \
   && [ -f cli/fig06a_sphere_uniform-000001.vtu ] && [ -f "$P/include/sprout.h" ] && [ -f "$P/share/doc/sprout/lua-api.md" ]; then ok "installed CLI runs an installed model; header and docs installed"
else bad "CLI" cli.log; fi
echo "$pass passed, $fails failed"
[ $fails -eq 0 ]
