# Shared by the e2e scripts (sourced; not a test itself): programs a test needs that may be absent,
# the shell counterpart of tests/libshape/test_resources.h. For a program scripts/setup.sh installs
# (gnuplot, Chromium), absence fails the test under CI=true (CI ran setup.sh) and elsewhere skips the
# part that needs it: "SKIPPED: why" on stdout, and `test_done`, the script's last command, exits with
# $BALLAST_TEST_SKIP_CODE, which ctest reports as skipped (tests/CMakeLists.txt), never as passed.
# Needs a fail function.
skipped_parts=()

skip_part() {
  echo "SKIPPED: $*"
  skipped_parts+=("$*")
}

# need_program VAR PACKAGE NAME...: VAR = the path of the first NAME on PATH; returns 1 if none is.
need_program() {
  local var=$1 package=$2 name found=""
  shift 2
  for name in "$@"; do
    found=$(command -v "$name" || true)
    [ -z "$found" ] || break
  done
  printf -v "$var" '%s' "$found"
  [ -z "$found" ] || return 0
  [ "${CI:-}" != true ] || fail "$1 (Debian package $package) is missing under CI=true (scripts/setup.sh installs it)"
  skip_part "$1 is not installed (Debian package $package)"
  return 1
}

test_done() {
  [ ${#skipped_parts[@]} -eq 0 ] || exit "${BALLAST_TEST_SKIP_CODE:-77}"
  exit 0
}
