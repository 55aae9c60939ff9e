-- names its stage files outside the output directory
local sprout = require "sprout"
return { mesh = sprout.cube { divisions = 2 }, name = "../escaped" }
