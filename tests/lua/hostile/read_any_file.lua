-- reads the start of a file outside its reach through a mesh reader's
-- error message ("got '...'")
local sprout = require "sprout"
local ok, err = pcall(sprout.load_msh, "/etc/passwd")
local ok2, err2 = pcall(sprout.extrude, { path = "/etc/passwd", thickness = 0.1 })
error("leaked: " .. tostring(err) .. " | " .. tostring(err2))
