-- compiles a function to bytecode and loads it back
local sprout = require "sprout"
local f = assert(load(string.dump(function() return 42 end)))
assert(f() == 42)
return { mesh = sprout.cube { divisions = 2 } }
