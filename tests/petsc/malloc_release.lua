-- A freed large array leaves the process's resident memory (glibc malloc
-- serves it by mmap and returns it), in a build with PETSc too, whose
-- Debian libraries turn that off as they load (sprout_mpi_init, which the
-- CLI calls first, turns it back on). Linux: resident pages from
-- /proc/self/statm.
local function resident_mib()
  local f = assert(io.open("/proc/self/statm"))
  local _, rss = f:read("n", "n")
  f:close()
  return rss * 4096 / 2 ^ 20
end
collectgarbage()
local before = resident_mib()
local s = string.rep("x", 128 * 2 ^ 20) -- one block of 128 MiB, touched
local held = resident_mib()
s = nil
collectgarbage()
collectgarbage()
local after = resident_mib()
print(string.format("resident: %.0f MiB, %.0f with 128 MiB held, %.0f after it is freed",
  before, held, after))
assert(held - before > 100, "the 128 MiB string was not resident")
assert(after - before < 32, string.format("%.0f MiB of the freed string still resident",
  after - before))
