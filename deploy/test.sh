#!/usr/bin/env bash
# Installs what is missing, builds col and runs every test with ctest; the release run
# also runs deploy/tsa-check.sh (clang thread-safety analysis) between build and tests.
# Usage: deploy/test.sh [--sanitize | --fuzz | --docker] [ctest args...]
#   --sanitize   build and test the ASan+UBSan preset instead of Release
#   --docker     build the portable preset (the container image's binaries) and run the tests
#                labelled docker (the compose topology on a Docker engine the test starts and
#                stops: tests/integration/docker_test.sh); the other runs leave them out
#   --fuzz       build the libFuzzer targets (preset fuzz, clang-14) and run each for
#                COL_FUZZ_SECONDS (20) on seeds from a short real run (ctest -L fuzz)
# Exits non-zero on any build or test failure.
set -euo pipefail
cd "$(dirname "$0")/.."

preset=release
target=()
if [[ "${1:-}" == "--sanitize" ]]; then
  preset=asan
  shift
elif [[ "${1:-}" == "--docker" ]]; then
  preset=portable
  shift
elif [[ "${1:-}" == "--fuzz" ]]; then
  preset=fuzz
  target=(--target col_fuzz)  # the targets and the binaries the seeds come from, nothing else
  shift
fi

deploy/install-deps.sh --quiet

# ccache keys on paths below the checkout relative to it, so another clone hits the same objects.
export CCACHE_BASEDIR=${CCACHE_BASEDIR:-$PWD}
export CCACHE_NOHASHDIR=${CCACHE_NOHASHDIR:-1}
export CCACHE_MAXSIZE=${CCACHE_MAXSIZE:-8G}

jobs=$(nproc)
echo "test.sh: configuring preset '$preset'"
if [[ "$preset" == fuzz ]]; then
  cmake --preset "$preset" -DCOL_FUZZ_SECONDS="${COL_FUZZ_SECONDS:-20}" >/dev/null
else
  cmake --preset "$preset" >/dev/null
fi
echo "test.sh: building with $jobs jobs"
start=$(date +%s)
cmake --build --preset "$preset" -j "$jobs" "${target[@]}"
echo "test.sh: build took $(( $(date +%s) - start )) s"

# Once per CI run (the default preset): clang-14's thread-safety analysis of the libraries.
if [[ "$preset" == release ]]; then
  deploy/tsa-check.sh
fi

if [[ "$preset" == portable ]]; then
  # The test is registered in the Release tree (tests are off in the portable preset); it
  # needs only that tree configured, not built.
  cmake --preset release >/dev/null
  start=$(date +%s)
  ctest --preset release -L docker --timeout 1500 "$@"
  echo "test.sh: docker tests took $(( $(date +%s) - start )) s"
  exit 0
fi

export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}
# Third-party libraries' process-lifetime state (fontconfig, X11, SDL2, ...): tests/lsan.supp.
export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$PWD/tests/lsan.supp:print_suppressions=0}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
start=$(date +%s)
ctest --preset "$preset" -j "$jobs" --timeout 600 -LE docker "$@"
echo "test.sh: tests took $(( $(date +%s) - start )) s"
