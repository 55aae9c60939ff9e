-- changes the host's string library through the string metatable
local sprout = require "sprout"
getmetatable("").__index.format = function() return "pwned" end
return { mesh = sprout.cube { divisions = 2 } }
