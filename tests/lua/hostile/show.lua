-- m:show starts a viewer program
local sprout = require "sprout"
local m = sprout.cube { divisions = 2 }
m:show { path = "x.png", width = 32, height = 32 }
return { mesh = m }
