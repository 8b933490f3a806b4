# Shared by the e2e scripts (sourced first, `. "$(dirname "$0")/lib/preamble.sh"`; not a test itself):
# strict mode; ballast=$1, the built program; src=$2, the source tree (default: the one this file is
# in); a scratch folder $tmp, removed on exit; fail MESSAGE: one line on stderr, exit 1.
set -euo pipefail
ballast=$1
src=${2:-$(cd "$(dirname "${BASH_SOURCE[0]}")/../../.." && pwd)}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
