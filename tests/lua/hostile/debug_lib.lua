-- reaches the registry
local sprout = require "sprout"
local r = debug.getregistry()
return { mesh = sprout.cube { divisions = 2 } }
