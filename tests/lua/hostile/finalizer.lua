-- a finalizer (finalizers run outside the limits)
local sprout = require "sprout"
setmetatable({}, { __gc = function() while true do end end })
return { mesh = sprout.cube { divisions = 2 } }
