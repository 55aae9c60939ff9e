-- loads a (mangled) binary chunk
local sprout = require "sprout"
assert(load("\27Lua\84\0\25\147\13\10\26\10\4\8\8\120\86" .. string.rep("\255", 64)))()
return { mesh = sprout.cube { divisions = 2 } }
