#!/usr/bin/env bash
# `sprout run` with model parameters (--params, --param, --set, --sweep),
# user errors without sprout's own traceback, the progress line (drawn on
# a terminal, absent from a pipe) and the restart with huge pages.
# usage: cli_runs.sh SPROUT SOURCE_DIR [sanitize|plain]
set -u
SPROUT=$1
SRC=$2
BUILD_KIND=${3:-plain}
W=$(mktemp -d)
trap 'rm -rf "$W"' EXIT
cd "$W"
fails=0
pass=0
ok() { echo "ok   $1"; pass=$((pass+1)); }
bad() { echo "FAIL $1"; fails=$((fails+1)); }

cat > grow.lua <<'EOM'
local sprout = require "sprout"
local P = sprout.params { rate = { 1, "growth rate per unit time" }, divisions = 2 }
return { mesh = sprout.cube { divisions = P.divisions }, options = { dt = 0.1, steps = 3 },
  interaction = function(m) m:growth(P.rate, P.rate, 0) end }
EOM

# --params lists name, value used and help, and runs nothing
"$SPROUT" run grow.lua --params --param rate=3 -o p0 >params.out 2>&1
if grep -Eq '^rate +3 +growth rate per unit time$' params.out && grep -Eq '^divisions +2 *$' params.out \
   && [ ! -e p0/grow.pvd ]; then ok params_list; else bad params_list; cat params.out; fi

# --param and --set change what the model builds and grows
"$SPROUT" run grow.lua -o d >/dev/null 2>&1
"$SPROUT" run grow.lua -o d2 >/dev/null 2>&1
"$SPROUT" run grow.lua -o r2 --param rate=2 >/dev/null 2>&1
"$SPROUT" run grow.lua -o s3 --set divisions=3 --set rate=2 >/dev/null 2>&1
if cmp -s d/grow-000003.vtu d2/grow-000003.vtu && ! cmp -s d/grow-000003.vtu r2/grow-000003.vtu \
   && cmp -s d/grow-000000.vtu r2/grow-000000.vtu && grep -q 'NumberOfCells="162"' s3/grow-000000.vtu; then
  ok params_override
else bad params_override; fi

# unknown names are refused, naming what the model declares
for c in "--param rte=2|has no parameter rte (it declares: divisions, rate)" \
         "--set rte=2|unknown option 'rte'" "--param rate=fast|parameter rate wants a number"; do
  args=${c%%|*} want=${c#*|}
  # shellcheck disable=SC2086
  if "$SPROUT" run grow.lua -o e $args >e.out 2>e.err; then bad "refuse '$args': exit 0"
  elif grep -qF -- "$want" e.err && ! grep -q prelude.lua e.err; then ok "refuse '$args'"
  else bad "refuse '$args'"; cat e.err; fi
done

# user errors: the message, no traceback through sprout's prelude
"$SPROUT" run nope.lua >/dev/null 2>nope.err
if [ "$(wc -l <nope.err)" -eq 1 ] && grep -q 'nope\.lua' nope.err; then ok missing_file; else bad missing_file; cat nope.err; fi
cat > boom.lua <<'EOM'
local sprout = require "sprout"
return { mesh = sprout.cube { divisions = 1 }, options = { dt = 0.1, steps = 2 },
  interaction = function(m, t, dt, step) if step == 2 then error("boom") end end }
EOM
"$SPROUT" run boom.lua -o b >/dev/null 2>boom.err
if [ "$(grep -c 'stack traceback' boom.err)" -eq 1 ] && grep -q 'boom\.lua:3' boom.err && ! grep -q prelude.lua boom.err; then
  ok one_traceback
else bad one_traceback; cat boom.err; fi

# the same in a script and in the REPL: sprout's prelude frames are not shown
cat > sboom.lua <<'EOM'
local ok = pcall(sprout.run_model, 42)
sprout.options { dt = 0.1, steps = 2 }
sprout.run { mesh = sprout.cube { divisions = 1 }, outdir = "sb", quiet = true,
  interaction = function(m, t, dt, step) if step == 2 then error("boom") end end }
EOM
"$SPROUT" script sboom.lua >/dev/null 2>sboom.err
if [ "$(grep -c 'stack traceback' sboom.err)" -eq 1 ] && grep -q 'sboom\.lua:4' sboom.err && ! grep -q 'prelude.lua\|tail calls' sboom.err; then
  ok script_traceback
else bad script_traceback; cat sboom.err; fi
printf 'dofile("sboom.lua")\n' | "$SPROUT" repl >/dev/null 2>rboom.err
if grep -q 'sboom\.lua:4' rboom.err && ! grep -q 'prelude.lua\|repl.lua\|tail calls' rboom.err; then
  ok repl_traceback
else bad repl_traceback; cat rboom.err; fi
printf 'sprout.run_model({})\n' | "$SPROUT" repl >/dev/null 2>rm.err
if grep -q 'run_model: want the path of a model file, got a table' rm.err && ! grep -q 'attempt to index' rm.err; then
  ok run_model_table
else bad run_model_table; cat rm.err; fi

# sprout render: a user error is one line, no traceback
"$SPROUT" render no-such-stage.vtu >/dev/null 2>rn.err
if [ "$(wc -l <rn.err)" -eq 1 ] && grep -q 'no-such-stage\.vtu: cannot open' rn.err; then ok render_missing_file
else bad render_missing_file; cat rn.err; fi

# a flat element is said once per run, naming the element
cat > flat.lua <<'EOM'
local sprout = require "sprout"
return { mesh = sprout.mesh_from_arrays({0,0,0, 1,0,0, 0,1,0, 0.3,0.3,0.01,  0,0,-1}, {1,2,3,4, 1,3,2,5}),
  options = { dt = 0.1, steps = 3 }, interaction = function(m) m:growth(1, 1, 1) end }
EOM
"$SPROUT" run flat.lua -o fl >flat.out 2>&1
if [ "$(grep -c 'warning: stage 0: 1 of 2 elements have quality below 0.1 (element 0, 0-based: 0.0657)' flat.out)" -eq 1 ] \
   && [ "$(grep -c 'quality below' flat.out)" -eq 1 ]; then ok quality_warning
else bad quality_warning; cat flat.out; fi
"$SPROUT" run grow.lua -o gq >gq.out 2>&1
if ! grep -q 'quality below' gq.out; then ok no_quality_warning; else bad no_quality_warning; cat gq.out; fi

# a sweep: one folder per value, each as the single run with that value
"$SPROUT" run grow.lua -o sw --sweep rate=1,2 >sweep.out 2>&1
if cmp -s sw/rate=1/grow-000003.vtu d/grow-000003.vtu && cmp -s sw/rate=2/grow-000003.vtu r2/grow-000003.vtu; then
  ok sweep
else bad sweep; cat sweep.out; fi

# the isotropic substitution is said once: grow.lua sets KPAR = KPAR2 = rate,
# KPER = 0 with no polariser (3 steps); fig12b has its POL gradient
"$SPROUT" run grow.lua -o w1 >w1.out 2>&1
"$SPROUT" run "$SRC/models/fig12b_cube_kpar.lua" -o w2 >w2.out 2>&1
if [ "$(grep -c 'warning: step 1: 48 of 48 elements have unequal growth rates but no polariser gradient' w1.out)" -eq 1 ] \
   && [ "$(grep -c warning w1.out)" -eq 1 ] && ! grep -q warning w2.out && grep -q 'stage   35' w2.out; then
  ok unpolarised_warning
else bad unpolarised_warning; cat w1.out; fi

# progress: nothing extra in a pipe; on a terminal (script(1)) the line is drawn
"$SPROUT" run grow.lua -o q1 >pipe.out 2>&1
if ! grep -q 'step 1 of' pipe.out && ! grep -q $'\r' pipe.out; then ok progress_pipe; else bad progress_pipe; fi
if command -v script >/dev/null; then
  script -qec "'$SPROUT' run grow.lua -o q2" /dev/null >tty.out 2>&1
  if grep -q 'step 3 of 3, t = 0.2, last step' tty.out && grep -q $'\r\033\\[K' tty.out; then ok progress_tty
  else bad progress_tty; cat -v tty.out; fi
else
  bad "progress_tty: script(1) is not installed"
fi

# huge pages: from a plain environment the CLI runs with glibc's malloc
# handing out transparent huge pages (GLIBC_TUNABLES=glibc.malloc.hugetlb=1,
# by restarting itself once), and a large mesh's memory is in them; a
# GLIBC_TUNABLES the user set is kept as it is. Without the tunable (a
# host that embeds the library, or GLIBC_TUNABLES set empty) the library
# still advises its own large arrays (lib/memory.c): huge pages too, fewer.
cat > thp.lua <<'EOM'
print("tunables=" .. tostring(os.getenv("GLIBC_TUNABLES")))
local m = sprout.sphere { radius = 1, resolution = 14 }
m:step(function(m) m:field("KPAR"):fill(1) end)
for l in io.lines("/proc/self/smaps_rollup") do
  local kb = l:match("^AnonHugePages:%s+(%d+)")
  if kb then print("hugekb=" .. kb) end
end
EOM
env -i PATH=/usr/bin:/bin "$SPROUT" script thp.lua >thp1.out 2>&1
env -i PATH=/usr/bin:/bin GLIBC_TUNABLES=glibc.malloc.check=0 "$SPROUT" script thp.lua >thp2.out 2>&1
env -i PATH=/usr/bin:/bin GLIBC_TUNABLES= "$SPROUT" script thp.lua >thp3.out 2>&1
thp=$(sed -n 's/.*\[\(.*\)\].*/\1/p' /sys/kernel/mm/transparent_hugepage/enabled 2>/dev/null)
huge1=$(sed -n 's/^hugekb=//p' thp1.out) huge3=$(sed -n 's/^hugekb=//p' thp3.out)
if grep -qx 'tunables=glibc.malloc.hugetlb=1' thp1.out && grep -qx 'tunables=glibc.malloc.check=0' thp2.out \
   && grep -qx 'tunables=' thp3.out; then ok huge_pages_tunable
else bad huge_pages_tunable; cat thp1.out thp2.out thp3.out; fi
case "$BUILD_KIND:$thp" in
  sanitize:madvise|sanitize:always)
    # AddressSanitizer allocates through its own allocator, which the
    # tunable does not reach; the library's advice does (its large blocks
    # are mappings of their own)
    if [ "${huge3:-0}" -gt 20000 ]; then
      ok "huge_pages_used (sanitizer build: ${huge3} KiB from the library's advice, ${huge1:-none} with the tunable)"
    else bad "huge_pages_used (sanitizer build: ${huge3:-none} KiB in huge pages without the tunable)"; fi ;;
  plain:madvise)
    # madvise (Debian's default): the library's advice gives its arrays
    # huge pages, the tunable the rest of the heap as well
    if [ "${huge3:-0}" -gt 20000 ] && [ "${huge1:-0}" -gt "${huge3:-0}" ]; then
      ok "huge_pages_used (THP madvise: ${huge1} KiB with the tunable, ${huge3} KiB from the library's advice alone)"
    else bad "huge_pages_used (THP madvise: ${huge1:-none} KiB with the tunable, ${huge3:-none} without)"; fi ;;
  plain:always)
    if [ "${huge1:-0}" -gt 20000 ] && [ "${huge3:-0}" -gt 20000 ]; then
      ok "huge_pages_used (THP always: ${huge1} KiB with the tunable, ${huge3} KiB without)"
    else bad "huge_pages_used (THP always: ${huge1:-none} KiB with the tunable, ${huge3:-none} without)"; fi ;;
  *:never)
    if [ "${huge1:-1}" -eq 0 ] && [ "${huge3:-1}" -eq 0 ]; then ok "huge_pages_used (THP never on this machine: none used)"
    else bad "huge_pages_used: THP is never, yet ${huge1:-none} and ${huge3:-none} KiB"; fi ;;
  *) bad "huge_pages_used: no /sys/kernel/mm/transparent_hugepage/enabled" ;;
esac

echo "$pass passed, $fails failed"
[ "$fails" -eq 0 ]
