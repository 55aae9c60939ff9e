-- runs its mesh into a directory of its choice
local sprout = require "sprout"
local m = sprout.cube { divisions = 2 }
sprout.run { mesh = m, outdir = "/tmp/sprout-pwned" }
return { mesh = m }
