-- lifts its own limits
local sprout = require "sprout"
return { mesh = sprout.cube { divisions = 2 }, options = { lua_instruction_limit = 0 } }
