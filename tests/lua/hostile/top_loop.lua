-- never returns from its top level
local sprout = require "sprout"
while true do end
return { mesh = sprout.cube { divisions = 2 } }
