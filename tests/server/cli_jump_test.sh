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
expect 2 "no subcommand" --
expect 2 "missing apex" -- jump --alpha-td 1.2;  contains "$err" "apex" "names apex"
expect 2 "bad vx" -- jump --y 1.2 --vx -1 --alpha-td 1.2;  contains "$err" "apex.vx" "names apex.vx"
expect 2 "bad k" -- jump --k-over-m 0 --y 1.2 --vx 1 --alpha-td 1.2;  contains "$err" "slip.k_over_m" "names k_over_m"
expect 2 "not a number" -- jump --y abc --vx 1 --alpha-td 1.2
expect 2 "nan height" -- jump --y 1.2 --vx 2 --alpha-td 1.2 --foothold-height nan
contains "$err" "foothold_height: must be finite" "names foothold_height"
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
