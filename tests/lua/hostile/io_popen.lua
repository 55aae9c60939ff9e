-- reads a command's output
local sprout = require "sprout"
local p = io.popen("echo hello")
p:read("a"); p:close()
return { mesh = sprout.cube { divisions = 2 } }
