# Shared by the e2e scripts (sourced; not a test itself): `expect_bad TEXT ARGS...` runs
# "$ballast" ARGS and requires exit code 2 with exactly one line on stderr containing TEXT.
# Needs $ballast and a fail function.
expect_bad() {
  local want=$1; shift
  set +e
  msg=$("$ballast" "$@" 2>&1 >/dev/null)
  code=$?
  set -e
  [ $code -eq 2 ] || fail "exit code $code for $*: $msg"
  [ "$(echo "$msg" | wc -l)" -eq 1 ] || fail "more than one line: $msg"
  grep -qF -- "$want" <<<"$msg" || fail "expected '$want' in: $msg"
}
