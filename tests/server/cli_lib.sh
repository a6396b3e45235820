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
