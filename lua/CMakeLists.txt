# The Lua binding and the sprout executable. Built against include/ only:
# lib/ is deliberately not on the include path (STYLE: the binding sees only
# the public header).
set(PRELUDE_C ${CMAKE_CURRENT_BINARY_DIR}/prelude.c)
add_custom_command(OUTPUT ${PRELUDE_C}
  COMMAND ${CMAKE_COMMAND} -DIN=${CMAKE_CURRENT_SOURCE_DIR}/prelude.lua -DOUT=${PRELUDE_C}
          -DNAME=sprout_prelude_lua -P ${PROJECT_SOURCE_DIR}/cmake/embed.cmake
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/prelude.lua ${PROJECT_SOURCE_DIR}/cmake/embed.cmake)

# the run-summary plot (lua/plot.lua), loaded by lua_render.c
set(PLOT_C ${CMAKE_CURRENT_BINARY_DIR}/plot.c)
add_custom_command(OUTPUT ${PLOT_C}
  COMMAND ${CMAKE_COMMAND} -DIN=${CMAKE_CURRENT_SOURCE_DIR}/plot.lua -DOUT=${PLOT_C}
          -DNAME=sprout_plot_lua -P ${PROJECT_SOURCE_DIR}/cmake/embed.cmake
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/plot.lua ${PROJECT_SOURCE_DIR}/cmake/embed.cmake)

# the REPL's Lua half (lua/repl.lua) and the API document its help() reads
set(REPL_C ${CMAKE_CURRENT_BINARY_DIR}/repl_lua.c)
add_custom_command(OUTPUT ${REPL_C}
  COMMAND ${CMAKE_COMMAND} -DIN=${CMAKE_CURRENT_SOURCE_DIR}/repl.lua -DOUT=${REPL_C}
          -DNAME=sprout_repl_lua -P ${PROJECT_SOURCE_DIR}/cmake/embed.cmake
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/repl.lua ${PROJECT_SOURCE_DIR}/cmake/embed.cmake)
set(API_MD_C ${CMAKE_CURRENT_BINARY_DIR}/api_md.c)
add_custom_command(OUTPUT ${API_MD_C}
  COMMAND ${CMAKE_COMMAND} -DIN=${PROJECT_SOURCE_DIR}/docs/lua-api.md -DOUT=${API_MD_C}
          -DNAME=sprout_api_md -P ${PROJECT_SOURCE_DIR}/cmake/embed.cmake
  DEPENDS ${PROJECT_SOURCE_DIR}/docs/lua-api.md ${PROJECT_SOURCE_DIR}/cmake/embed.cmake)

# line editing and history: libedit (BSD licence)
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBEDIT REQUIRED IMPORTED_TARGET libedit)

add_library(sprout_lua_obj OBJECT lua_sprout.c lua_render.c ${PRELUDE_C} ${PLOT_C})
target_include_directories(sprout_lua_obj PRIVATE ${PROJECT_SOURCE_DIR}/include)
# (the Lua headers only: a module takes Lua's symbols from the interpreter
# that loads it)
target_include_directories(sprout_lua_obj PRIVATE $<TARGET_PROPERTY:${SPROUT_LUA},INTERFACE_INCLUDE_DIRECTORIES>)
target_compile_definitions(sprout_lua_obj PRIVATE $<TARGET_PROPERTY:${SPROUT_LUA},INTERFACE_COMPILE_DEFINITIONS>)

# require "sprout" from a stock lua5.4: LUA_CPATH="build/lua/?.so" in the
# build tree; installed into lib/lua/5.4, where lua5.4 looks for the
# default prefix. One engine: the module links the shared library (a host
# that links libsprout and loads the module shares handles with it), and
# exports luaopen_sprout alone.
add_library(sprout_lua MODULE $<TARGET_OBJECTS:sprout_lua_obj>)
set_target_properties(sprout_lua PROPERTIES OUTPUT_NAME sprout PREFIX ""
                      INSTALL_RPATH "$ORIGIN/../.."
                      LINK_DEPENDS ${PROJECT_SOURCE_DIR}/cmake/lua_module.map)
target_link_libraries(sprout_lua PRIVATE sprout)
# nodelete: the engine's thread pools (OpenMP's, OpenBLAS's) outlive the
# Lua state; unmapping their code when lua_close unloads the module would
# crash the threads still waiting in it
target_link_options(sprout_lua PRIVATE
                    "LINKER:--version-script=${PROJECT_SOURCE_DIR}/cmake/lua_module.map"
                    "LINKER:-z,nodelete")

# The Lua layer for host applications (include/sprout_lua.h): the same
# objects as a shared library that exports sprout_lua_* and luaopen_sprout,
# linking libsprout and the system Lua (a host has its own Lua: not built
# with the vendored one).
if(NOT TARGET sprout_bundled_lua)
add_library(sprout_lua_embed SHARED $<TARGET_OBJECTS:sprout_lua_obj>)
set_target_properties(sprout_lua_embed PROPERTIES OUTPUT_NAME sprout_lua
                      VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}
                      LINK_DEPENDS ${PROJECT_SOURCE_DIR}/cmake/lua_embed.map)
target_include_directories(sprout_lua_embed PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
                                                   $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(sprout_lua_embed PUBLIC sprout ${SPROUT_LUA})
target_link_options(sprout_lua_embed PRIVATE
                    "LINKER:--version-script=${PROJECT_SOURCE_DIR}/cmake/lua_embed.map"
                    "LINKER:-z,nodelete")
set_target_properties(sprout_lua_embed PROPERTIES EXPORT_NAME sprout_lua)
add_library(sprout::sprout_lua ALIAS sprout_lua_embed)
endif()

# the sprout executable, at build/sprout
add_executable(sprout_cli cli.c cli_render.c repl.c ${REPL_C} ${API_MD_C} $<TARGET_OBJECTS:sprout_lua_obj>)
target_include_directories(sprout_cli PRIVATE ${PROJECT_SOURCE_DIR}/include)
target_link_libraries(sprout_cli PRIVATE sprout_static ${SPROUT_LUA} PkgConfig::LIBEDIT)
set_target_properties(sprout_cli PROPERTIES OUTPUT_NAME sprout
                      RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
