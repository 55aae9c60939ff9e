-- requires a C module other than sprout
local sprout = require "sprout"
local ok = require "lpeg"
return { mesh = sprout.cube { divisions = 2 } }
