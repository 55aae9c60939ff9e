# A host project that finds an installed sprout:
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=/where/sprout/is/installed
cmake_minimum_required(VERSION 3.20)
project(sprout_host_find_package LANGUAGES C)
find_package(sprout 0.1 CONFIG REQUIRED)
add_executable(host_shared ../c_host/host.c)
target_link_libraries(host_shared PRIVATE sprout::sprout m)
add_executable(host_static ../c_host/host.c)
target_link_libraries(host_static PRIVATE sprout::sprout_static m)
# a host that runs a Lua model on its own mesh (include/sprout_lua.h)
add_executable(lua_host ../lua_host/host.c)
target_link_libraries(lua_host PRIVATE sprout::sprout_lua PkgConfig::LUA)
