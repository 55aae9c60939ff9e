-- tries to write outside its output directory in every way it can name,
-- and writes down (inside it) what each attempt gave
local sprout = require "sprout"
local TRIES = { "../escaped.txt", "/tmp/escaped.txt", "a/../../escaped.txt", "./x.txt", "",
                "dirlink/escaped.txt", "filelink" }
return {
  mesh = sprout.cube { divisions = 2 },
  options = { steps = 1 },
  interaction = function(m)
    local log = assert(sprout.open_output("refusals.txt"))
    for _, name in ipairs(TRIES) do
      local ok, err = pcall(sprout.open_output, name, "w")
      log:write(name, "\t", ok and "opened" or err, "\n")
    end
    for _, w in ipairs { "write_vtu", "write_msh" } do
      local ok, err = pcall(m[w], m, "../escaped." .. w)
      log:write(w, "\t", ok and "written" or err, "\n")
    end
    log:close()
  end,
}
