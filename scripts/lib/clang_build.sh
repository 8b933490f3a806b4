# configure_clang_build DIR FUZZ: configure DIR with clang-14, AddressSanitizer and
# UndefinedBehaviorSanitizer (RelWithDebInfo keeps their reports readable; no benchmarks), with the
# libFuzzer targets if FUZZ is ON. Used by scripts/fuzz.sh (build-fuzz/) and scripts/test-all.sh
# --sanitize (build-asan/).
configure_clang_build() {
  local tool
  for tool in clang-14 clang++-14; do
    command -v $tool > /dev/null || { echo "$(basename "$0"): $tool not found: run scripts/setup.sh (Debian packages clang-14, libclang-rt-14-dev)" >&2; exit 1; }
  done
  CC=clang-14 CXX=clang++-14 cmake -S "$root" -B "$1" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DBALLAST_SANITIZE=ON -DBALLAST_FUZZ="$2" -DBALLAST_BENCHMARKS=OFF > /dev/null
}
