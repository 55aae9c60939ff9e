-- loads a C library
local sprout = require "sprout"
assert(package.loadlib("libc.so.6", "*"))
return { mesh = sprout.cube { divisions = 2 } }
