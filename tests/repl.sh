#!/usr/bin/env bash
# tests/repl.sh SPROUT SOURCE_DIR: `sprout repl` driven through a
# pseudo-terminal (tmux): line editing, completion, history kept across
# sessions, Ctrl-C in a loop and in a long m:step with the state kept,
# printing, help, a model at hand; then piped input (no prompts, long
# lines), LUA_INIT, -e, -l, -i.
set -uo pipefail
SPROUT=$(realpath "$1")
SRC=$(realpath "$2")
tmp=$(mktemp -d)
nsession=0
sock="$tmp/tmux.0.sock"
T() { tmux -S "$sock" "$@"; }
trap 'T kill-server 2>/dev/null; rm -rf "$tmp"' EXIT
pass=0 fails=0
ok() { echo "ok   $1"; pass=$((pass+1)); }
bad() { echo "FAIL $1"; fails=$((fails+1)); }

screen() { T capture-pane -p -J -S -2000 -t repl; }
# wait until the screen shows PATTERN (grep -E) at least N times (default 1)
wait_for() {
  local pat=$1 n=${2:-1} i
  for i in $(seq 1 100); do
    [ "$(screen | grep -cE -- "$pat")" -ge "$n" ] && return 0
    sleep 0.1
  done
  return 1
}
check() { # check NAME PATTERN [N]
  if wait_for "$2" "${3:-1}"; then ok "$1"; else bad "$1 (wanted /$2/)"; screen | tail -15; fi
}
# a session: the command's exit status is printed when it ends
start() { # each on its own server: a server being killed may still hold a socket
  T kill-server 2>/dev/null
  nsession=$((nsession+1))
  sock="$tmp/tmux.$nsession.sock"
  T -f /dev/null new-session -d -s repl -x 150 -y 50 \
    "cd '$tmp' && env TERM=xterm $* ; echo \"exit=\$?\"; sleep 30"
  wait_for "Ctrl-D quits" || { bad "banner"; screen; }
}
keys() { T send-keys -t repl "$@"; }
line() { T send-keys -t repl -l -- "$1"; T send-keys -t repl Enter; }

mkdir -p "$tmp/home"
HIST="$tmp/history"

# ------------------------------------------------------------ session 1
start env HOME="$tmp/home" SPROUT_HISTORY="$HIST" "$SPROUT" repl

# completion of a module field: sprout.sph<Tab> becomes sprout.sphere(
keys -l 'x = sprout.sph'; keys Tab; keys -l '{resolution = 2})'; keys Enter
check "Tab completes sprout.sph" '^> x = sprout\.sphere\(\{resolution = 2\}\)$'
line 'x:nvertices() > 0'
check "completed call runs" '^true$'

line 'm = sprout.cube{divisions = 8}'
# methods after ':' (several: listed); Ctrl-C at the prompt drops the line
keys -l 'm:fi'; keys Tab
check "Tab lists m:fi candidates" '^field  fields  fix$'
keys C-c
# a morphogen name inside m:field("
keys -l 'K = m:field("KPE'; keys Tab; keys Enter
check "Tab completes a morphogen name" '^> K = m:field\("KPER"\)$'

# printing
line 'm'
check "a mesh prints its summary" '^sprout\.mesh: 729 vertices, 3072 tetrahedra, t = 0, step 0, volume 8(\.0+)?, fields: KPAR KPAR2 KPER POL POL2$'
line 'K:fill(0.5); K[3] = 2'
line 'K'
check "a view prints name, length, min/max/mean" '^sprout\.view KPER: 729 values, min 0\.5, max 2, mean 0\.50205'
line '=math.abs(m:shape().volume - 8) < 1e-9'
check "=expr prints" '^true$' 2
line 'm:shape()'
check "a table prints as a table" '^  volume = 8(\.0+[0-9]*)?,?$'
line 'n = 0; for i, v in ipairs(K) do n = n + v end; return n == K:sum(), #K:copy()'
check "ipairs, sum, copy on a view" '^true[[:space:]]+729$'

# line editing: the left arrow moves the cursor (it inserted ^[[A before)
keys -l 'z = 1'; keys Left; keys -l '9'; keys Enter
line 'z'
check "left arrow edits the line" '^91$'
# history: up arrow recalls the previous line, edited
line 'answer = 6*7'
keys Up; keys BSpace; keys -l '8'; keys Enter
line 'answer'
check "up arrow recalls and edits a line" '^48$'

# Ctrl-C in an endless loop: back to the prompt, state kept
line 'while true do end'
sleep 0.3
keys C-c
check "Ctrl-C stops a loop" '(^|\^C)interrupted!$'
line 'z + answer'
check "state kept after Ctrl-C" '^139$'

# Ctrl-C in a long run of m:step: the step stops, m:step works again. A
# Ctrl-C that lands in the loop between two steps is the REPL's own
# "interrupted!" (correct too, but not the path checked here): the steps
# take most of the time on this mesh, and a miss is tried again.
line 'b = sprout.cube{divisions = 14}; b:field("KPAR"):fill(0.1)'
step_stops=0 others=0 stopped='interrupted(!| (before|after) step [0-9]+)'
for try in 1 2 3; do
  seen=$(screen | grep -cE -- "$stopped")
  line 'for i = 1, 1e6 do b:step() end'
  sleep 1
  keys C-c
  wait_for "$stopped" $((seen + 1)) || break
  if screen | grep -E -- "$stopped" | tail -n1 | grep -qE 'interrupted (before|after) step'; then
    step_stops=1; break
  fi
  others=$((others + 1))
done
if [ "$step_stops" -eq 1 ]; then ok "Ctrl-C stops a long m:step loop (try $((others + 1)))"
else bad "Ctrl-C stops a long m:step loop (wanted /interrupted (before|after) step N/)"; screen | tail -15; fi
line 's = b:stepnum(); b:step(); print(s > 0, b:stepnum() == s + 1)'
check "m:step works after the interrupt" '^true[[:space:]]+true$'

# help, from docs/lua-api.md
row=$(grep -F '`sprout.sphere{' "$SRC/docs/lua-api.md" | sed 's/^| *[^|]*| *//; s/ *|$//; s/`//g' | cut -c1-40)
line 'help(sprout.sphere)'
check "help(sprout.sphere) shows the doc's row" "$(printf '%s' "$row" | sed 's/[][().*^$+?{}|]/\\&/g')"
line 'help("dt")'
check "help of an option" '^option dt \(default 0\.05\)'
line 'last_line_marker = 1'
keys C-d
check "Ctrl-D quits" '^exit=0$'
grep -qF 'answer\040=\0406*8' "$HIST" && ok "history file written" || { bad "history file"; cat "$HIST"; }

# ------------------------------------------------------------ session 2
# a model at hand, history from session 1
start env HOME="$tmp/home" SPROUT_HISTORY="$HIST" "$SPROUT" repl "$SRC/models/fig06a_sphere_uniform.lua"
check "model loaded" 'model \(trusted\) in `model`, its mesh in `m`'
keys Up; keys Enter
line 'last_line_marker'
check "history kept across sessions" '^1$'
line 'step(2)'
check "step(2) with the model's options (dt 0.1)" '^sprout\.mesh: .* t = 0\.2, step 2,'
line 'sprout.options{dt = 0.05}; m:field("KPER"):fill(0)'
line 'step()'
check "an option changed, stepped again" '^sprout\.mesh: .* t = 0\.25, step 3,'
line 'run_to(0.35)'
check "run_to" '^sprout\.mesh: .* t = 0\.35, step 5,'
keys C-d
check "Ctrl-D quits (model)" '^exit=0$'

# ------------------------------------------------------------ session 3
# an unwritable HOME is no error
start env -u SPROUT_HISTORY HOME=/nonexistent/home "$SPROUT" -i
line '1 + 1'
check "REPL with an unwritable HOME" '^2$'
# a line typed longer than 4,095 bytes stays one line
line "s = \"$(head -c 5000 /dev/zero | tr '\0' 'y')\""
line '#s'
check "a 5,000-byte typed line" '^5000$'
keys C-d
check "quits with status 0 (unwritable HOME)" '^exit=0$'

# ------------------------------------------------------------ no terminal
long=$(head -c 5000 /dev/zero | tr '\0' 'x')
out=$(printf 'print(#"%s")\n1 + 1\nfor i = 1, 2 do\n  print("line", i)\nend\n=#debug.getregistry()["sprout.repl"].undocumented()\n' "$long" | "$SPROUT" repl 2>&1)
[ "$(printf '%s\n' "$out" | head -1)" = "5000" ] && ok "a 5,000-byte line is one line" || bad "long line: $out"
printf '%s\n' "$out" | grep -q '> ' && bad "prompts on piped input: $out" || ok "no prompts on piped input"
printf '%s\n' "$out" | grep -qx '2' && printf '%s\n' "$out" | grep -qx 'line	2' && ok "piped expressions and blocks" || bad "piped: $out"
[ "$(printf '%s\n' "$out" | tail -1)" = "0" ] && ok "help covers every function, method and option" ||
  { bad "undocumented:"; echo 'for _, x in ipairs(debug.getregistry()["sprout.repl"].undocumented()) do print(x) end' | "$SPROUT" repl; }
out=$(LUA_INIT='init_seen = 7' "$SPROUT" repl -e 'print(init_seen * 6)' </dev/null 2>&1)
[ "$out" = "42" ] && ok "LUA_INIT and -e" || bad "LUA_INIT: $out"
echo 'from_file = 5' > "$tmp/init.lua"
out=$(LUA_INIT="@$tmp/init.lua" "$SPROUT" -e 'print(from_file)' </dev/null 2>&1)
[ "$out" = "5" ] && ok "LUA_INIT=@file" || bad "LUA_INIT=@file: $out"
out=$(echo 'print(y, type(str.format))' | "$SPROUT" repl -e 'y = 5' -l string -e 'str = string' -i 2>&1)
[ "$out" = "5	function" ] && ok "-e, -l, -i" || bad "-e -l -i: $out"

echo "$pass passed, $fails failed"
[ "$fails" -eq 0 ]
