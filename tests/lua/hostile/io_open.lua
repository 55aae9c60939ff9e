-- writes a file where it likes
local sprout = require "sprout"
local f = assert(io.open(os.tmpname(), "w"))
f:write("x"); f:close()
return { mesh = sprout.cube { divisions = 2 } }
