-- loads another script, which would run unsandboxed
local sprout = require "sprout"
return sprout.load_model("other.lua")
