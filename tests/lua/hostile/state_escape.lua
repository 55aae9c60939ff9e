-- writes a state file outside its output directory
local sprout = require "sprout"
local m = sprout.cube { divisions = 2 }
m:write_state("../escaped.state")
return { mesh = m }
