-- what a sandboxed model may write: files in its output directory
local sprout = require "sprout"
local m = sprout.cube { divisions = 2 }
return {
  mesh = m,
  options = { steps = 2 },
  interaction = function(m, t, dt, step)
    m:growth(1, 1, 1)
    local f = assert(sprout.open_output("volumes.csv", step == 1 and "w" or "a"))
    f:write(step, ",", m:shape().volume, "\n")
    f:close()
    m:write_vtu("extra/step" .. step .. ".vtu")
    m:write_msh("mesh.msh")
  end,
}
