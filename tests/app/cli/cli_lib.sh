# Shared harness for the CLI tests (sourced). Expects $bin set; provides $out, $err, $work,
# expect, contains and finish.
fails=0; passes=0
work=$(mktemp -d); out=$work/out; err=$work/err
trap 'rm -rf "$work"' EXIT

expect() {  # expect CODE DESCRIPTION -- ARGS...: run the binary, check its exit code
  local code=$1 what=$2; shift 3
  "$bin" "$@" >"$out" 2>"$err"; local rc=$?
  if [ "$rc" -ne "$code" ]; then
    echo "FAIL: $what: exit $rc, expected $code"; sed 's/^/  stderr: /' "$err" | head -5
    fails=$((fails + 1)); return 1
  fi
  passes=$((passes + 1))
}
contains() {  # contains FILE PATTERN DESCRIPTION
  if grep -q -- "$2" "$1"; then passes=$((passes + 1)); else echo "FAIL: $3 (no '$2')"; fails=$((fails + 1)); fi
}
check() {  # check DESCRIPTION COMMAND...: a condition that must hold
  local what=$1; shift
  if "$@"; then passes=$((passes + 1)); else echo "FAIL: $what"; fails=$((fails + 1)); fi
}
finish() {
  echo "$passes passed, $fails failed"
  [ "$fails" -eq 0 ]
}
lacks() {  # lacks FILE PATTERN DESCRIPTION: the (basic) regular expression must not occur
  if grep -q -- "$2" "$1"; then
    echo "FAIL: $3 (has '$2')"; grep -m 3 -- "$2" "$1" | sed 's/^/  /'; fails=$((fails + 1))
  else passes=$((passes + 1)); fi
}
# usage_error "slipstep SUB" MESSAGE usage|list DESCRIPTION -- ARGS...: exit 2, and stderr is
# exactly two lines: "slipstep SUB: MESSAGE" and "run 'slipstep SUB --help' for usage" (or
# "for the list"); never the whole help.
usage_error() {
  local sub=$1 msg=$2 for=usage what=$4
  [ "$3" = list ] && for="the list"
  shift 5
  expect 2 "$what" -- "$@" || return
  local want="$sub: $msg
run '$sub --help' for $for"
  if [ "$(cat "$err")" = "$want" ]; then passes=$((passes + 1)); else
    echo "FAIL: $what: stderr is not the two expected lines"
    printf '%s\n' "$want" | sed 's/^/  want: /'; head -5 "$err" | sed 's/^/  got:  /'; fails=$((fails + 1))
  fi
}
# plain FILE DESCRIPTION: text for people: no CLI11 jargon ("At Most 1 required but received
# 2", "INT:INT in [1 - 64]", "Could not convert", ...) and no 16-digit numbers (a range bound
# of std::numeric_limits<double>::max() prints 309 of them).
plain() {
  lacks "$1" 'At Most\|required but received\|Excludes\|excludes --\|not in range\|Could not convert\|The following argument\|A subcommand is required\|INT:\|UINT:\|FLOAT:\|INT in \[\|[0-9]\{16,\}' "$2"
}
