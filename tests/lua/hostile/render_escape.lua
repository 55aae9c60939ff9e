-- draws a picture outside its output directory
local sprout = require "sprout"
local m = sprout.cube { divisions = 2 }
m:render { path = "../escaped.png", width = 32, height = 32 }
return { mesh = m }
