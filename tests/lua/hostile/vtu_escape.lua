-- writes a stage outside its output directory
local sprout = require "sprout"
local m = sprout.cube { divisions = 2 }
m:write_vtu("../escaped.vtu")
return { mesh = m }
