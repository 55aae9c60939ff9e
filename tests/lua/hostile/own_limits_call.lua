-- lifts its own limits through the module
local sprout = require "sprout"
sprout.options { lua_memory_mib = 0 }
return { mesh = sprout.cube { divisions = 2 } }
