-- runs a shell command
local sprout = require "sprout"
os.execute("true")
return { mesh = sprout.cube { divisions = 2 } }
