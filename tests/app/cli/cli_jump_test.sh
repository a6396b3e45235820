#!/usr/bin/env bash
# `slipstep jump` as a user meets it: exit codes 0 / 1 / 2, JSON on stdout, errors on stderr.
# usage: cli_jump_test.sh SLIPSTEP DATA_DIR
set -u
bin=$1; data=$2
source "$(dirname "$0")/cli_lib.sh"

expect 0 "--help" -- --help;                     contains "$out" "jump" "top-level help lists jump"
expect 0 "--version" -- --version;               contains "$out" "slipstep [0-9]" "version printed"
expect 0 "jump --help" -- jump --help;           contains "$out" "--alpha-td" "jump help lists flags"
expect 0 "fig3 request" -- jump "$data/requests/jump_fig3.json"
contains "$out" '"next_apex"' "step object printed"
contains "$out" '"actuator"' "actuator range printed"
expect 0 "flags only" -- jump --k-over-m 500 --y 1.4 --vx 2 --alpha-td 1.3962634015954636 --compact
check "--compact is one line" test "$(wc -l <"$out")" -eq 1
expect 0 "flags override file" -- jump "$data/requests/jump_fig3.json" --l-to 1.1
contains "$out" '"l_to": 1\.\(1\|0999999\)' "l_to taken from the flag"
expect 1 "infeasible: apex too low" -- jump --y 0.5 --vx 2 --alpha-td 1.2
contains "$out" '"status": "apex_too_low"' "status on stdout"
contains "$err" "infeasible" "reason on stderr"
expect 1 "infeasible: actuator bound" -- jump "$data/requests/jump_fig3.json" --actuator-max 0.01
contains "$out" "actuator_out_of_bounds" "actuator status"
expect 2 "unknown flag" -- jump --bogus
contains "$err" "bogus" "names the flag"

# ---- the subcommand word (issue: "A subcommand is required" for a typo and for `help`) ----
usage_error "slipstep" "unknown subcommand 'plna'; did you mean 'plan'?" list "misspelt subcommand" -- plna req.json
usage_error "slipstep" "unknown subcommand 'plna'; did you mean 'plan'?" list "misspelt subcommand, --help" -- plna --help
usage_error "slipstep" "unknown subcommand 'volcano'; subcommands: jump, terrain, segment, plan, serve, experiment, model, execute, walk, campaign, envelope, view" list "unknown subcommand, nothing near" -- volcano
usage_error "slipstep" "a subcommand is required: one of jump, terrain, segment, plan, serve, experiment, model, execute, walk, campaign, envelope, view" list "no subcommand" --
usage_error "slipstep experiment" "unknown subcommand 'sped'; did you mean 'speed'?" list "misspelt nested subcommand" -- experiment sped x.json
expect 0 "help" -- help
"$bin" --help >"$work/help.txt" 2>&1
check "'slipstep help' is 'slipstep --help'" cmp -s "$out" "$work/help.txt"
for sub in jump "terrain generate" "terrain generate stairs" "experiment sweep" serve; do
  # shellcheck disable=SC2086  # $sub is words
  expect 0 "help $sub" -- help $sub
  "$bin" $sub --help >"$work/help.txt" 2>&1
  check "'slipstep help $sub' is 'slipstep $sub --help'" cmp -s "$out" "$work/help.txt"
  contains "$out" "Usage: slipstep $sub " "help $sub: usage names the subcommand"
done
usage_error "slipstep" "unknown subcommand 'plna'; did you mean 'plan'?" list "help of an unknown subcommand" -- help plna

# ---- usage errors: one line and a pointer, not the whole help ----
usage_error "slipstep jump" "unknown option '--bogus'" usage "unknown flag, one line" -- jump --bogus
usage_error "slipstep jump" "unknown option '--alpah-to'; did you mean '--alpha-to'?" usage "misspelt flag" -- jump --alpah-to 1.1 --y 1.2 --vx 2
usage_error "slipstep jump" "--y: expected a number, got 'abc'" usage "not a number, one line" -- jump --y abc --vx 1 --alpha-td 1.2
usage_error "slipstep jump" "--y: needs a number after it" usage "flag without its value" -- jump --vx 1 --alpha-td 1.2 --y
usage_error "slipstep jump" "REQUEST: no such file: /nonexistent/request.json" usage "missing request file" -- jump /nonexistent/request.json
# CLI11's option-group words ("At Most 1 required but received 2", "--alpha-to excludes --l-to").
usage_error "slipstep jump" "--alpha-to and --l-to exclude each other (give one take-off choice)" usage "alpha_to and l_to" -- jump --alpha-to 2 --l-to 1 --y 1.2 --vx 2 --alpha-td 1.2

usage_error "slipstep serve" "--workers: must be an integer in [1, 64], got '1.5'" usage "serve --workers 1.5" -- serve --workers 1.5
usage_error "slipstep serve" "--max-line: must be an integer in [16, 17179869184], got '-1'" usage "serve --max-line -1" -- serve --max-line -1

# ---- every help text: exit codes, -o, the service's methods, plain words ----
helps=(jump terrain "terrain generate" segment plan serve experiment "experiment speed" "experiment height"
       "experiment sweep" model execute walk campaign envelope)
for k in gaussian-steps stairs gaps ramp water mixed; do helps+=("terrain generate $k"); done
"$bin" --help >"$work/help_top.txt"
plain "$work/help_top.txt" "top-level help in plain words"
contains "$work/help_top.txt" "^  3  internal error" "top-level help states exit 3"
for sub in "${helps[@]}"; do
  f=$work/help_${sub// /_}.txt
  # shellcheck disable=SC2086
  "$bin" $sub --help >"$f" 2>&1 || { echo "FAIL: $sub --help exits $?"; fails=$((fails + 1)); }
  plain "$f" "$sub --help in plain words"
  contains "$f" "^Exit codes:" "$sub --help states its exit codes"
  for c in 0 2 3; do contains "$f" "^  $c  " "$sub --help: exit $c"; done
done
for sub in jump plan "experiment speed" "experiment height" execute walk; do
  contains "$work/help_${sub// /_}.txt" "^  1  " "$sub --help: exit 1 (no feasible answer)"
done
# Every subcommand that writes a result takes -o (serve answers on stdout and says so).
for sub in jump segment plan "experiment speed" "experiment height" "experiment sweep" model execute walk \
           "terrain generate gaussian-steps" "terrain generate stairs" "terrain generate gaps" \
           "terrain generate ramp" "terrain generate water" "terrain generate mixed"; do
  contains "$work/help_${sub// /_}.txt" "^  -o,--output " "$sub --help: -o,--output"
done
contains "$work/help_serve.txt" "no -o,--output" "serve --help says it has no output file"
for robot in "Tamaddoni 3-link" "Guo 4-link" "Garofalo 5-DOF biped"; do
  contains "$work/help_execute.txt" "$robot" "execute --help names the $robot"
done
# The service's own list of methods (its `version` answer) is in both helps.
echo '{"jsonrpc": "2.0", "id": 1, "method": "version"}' | "$bin" serve >"$work/version.json" 2>/dev/null
methods=$(python3 -c 'import json, sys; print(" ".join(json.load(open(sys.argv[1]))["result"]["methods"]))' "$work/version.json")
check "the service lists its methods" test -n "$methods"
serve_line=$(grep '^  serve ' "$work/help_top.txt")
for m in $methods; do
  check "top-level help: serve lists the method $m" grep -q "[ :,]$m[,;]" <<<"$serve_line"
  contains "$work/help_serve.txt" "^  $m  " "serve --help describes the method $m"
done
check "top-level help: serve lists \$/cancelRequest" grep -q 'notification \$/cancelRequest' <<<"$serve_line"
contains "$work/help_serve.txt" '^  \$/cancelRequest ' "serve --help describes \$/cancelRequest"
# Wrong invocations read as plainly as the helps.
for args in "jump --bogus" "jump --alpha-to 2 --l-to 1 --y 1 --vx 1 --alpha-td 1" "jump --y abc" "serve --workers 0" \
            "serve --workers 1.5" "serve --max-line -1" "serve --max-depth 1e9" "plna" "" "terrain" "terrain generate" \
            "experiment" "experiment sweep x.json --jobs 0" "model" "segment" "terrain generate stairs --sigma 1" \
            "serve --queue 0" "serve --max-time 0" "serve --max-time abc" "serve --data-root /nonexistent/dir"; do
  # shellcheck disable=SC2086
  "$bin" $args >/dev/null 2>"$work/wrong.txt"
  plain "$work/wrong.txt" "'slipstep $args' in plain words"
  check "'slipstep $args': at most two lines" test "$(wc -l <"$work/wrong.txt")" -le 2
done
expect 2 "serve: a data root that is no directory" -- serve --data-root /nonexistent/dir </dev/null
contains "$err" "--data-root" "names --data-root"
expect 2 "serve: a time cap out of range" -- serve --max-time 1e9 </dev/null
contains "$err" "--max-time" "names --max-time"
expect 2 "missing apex" -- jump --alpha-td 1.2;  contains "$err" "apex" "names apex"
expect 2 "bad vx" -- jump --y 1.2 --vx -1 --alpha-td 1.2;  contains "$err" "apex.vx" "names apex.vx"
expect 2 "bad k" -- jump --k-over-m 0 --y 1.2 --vx 1 --alpha-td 1.2;  contains "$err" "slip.k_over_m" "names k_over_m"
expect 2 "not a number" -- jump --y abc --vx 1 --alpha-td 1.2
expect 2 "nan height" -- jump --y 1.2 --vx 2 --alpha-td 1.2 --foothold-height nan
contains "$err" "foothold_height: must be a finite number" "names foothold_height"
expect 2 "nan alpha_to" -- jump --y 1.2 --vx 2 --alpha-td 1.2 --alpha-to nan
expect 2 "zero l_to flag" -- jump --y 1.2 --vx 2 --alpha-td 1.2 --l-to 0
contains "$err" "l_to: must be in (0, 100\] m" "names l_to"
expect 2 "tiny k" -- jump --k-over-m 1e-310 --y 1.2 --vx 2 --alpha-td 1.2
contains "$err" "slip.k_over_m" "names k_over_m range"
expect 2 "missing file" -- jump /nonexistent/request.json
tmp=$work/req.json; echo '{"apex": {"x": 0, "y": 1.2, "vx": 2}, "alpha_td": "steep"}' >"$tmp"
expect 2 "wrong type in file" -- jump "$tmp";    contains "$err" "alpha_td: must be a number" "names alpha_td"
echo '{not json' >"$tmp"
expect 2 "broken json" -- jump "$tmp";           contains "$err" "not valid JSON" "says not JSON"

finish
