#!/usr/bin/env bash
# AddressSanitizer + UndefinedBehaviorSanitizer build of the library, the CLI and the tests (g++,
# -O1) into ${LUCENT_SANITIZE_BUILD_DIR:-build-sanitize}, then CTest on it. Every sanitizer report
# fails the run: reports are written to <build>/sanitizer-reports/ by every process (the CLI runs
# the tests start included, whose exit code a test may expect to be 1), and any file there is a
# failure. PoCL and its LLVM are not built with ASan: scripts/sanitize.supp holds the
# LeakSanitizer suppressions they need, each one narrow and explained.
# Usage: bash scripts/sanitize.sh [extra ctest arguments, e.g. -R malformed]
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
build=${LUCENT_SANITIZE_BUILD_DIR:-build-sanitize}
san="-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer"
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1" \
  -DCMAKE_CXX_FLAGS="$san" -DCMAKE_EXE_LINKER_FLAGS="$san" -DCMAKE_SHARED_LINKER_FLAGS="$san" \
  -DLUCENT_BUILD_BENCH=OFF >&2
cmake --build "$build" -j"$(nproc)" >&2

reports="$PWD/$build/sanitizer-reports"
rm -rf "$reports" && mkdir -p "$reports"
# intercept_tls_get_addr=0: GCC 12's sanitizer runtime (and LLVM's up to 16) takes a dynamic TLS
# block whose address is 16 bytes past a page boundary for one with a pre-2.25 glibc header and
# reads the words before it as its bounds; a malloc'd block lands there by chance, and then
# LeakSanitizer's tracer crashes at exit ("Tracer caught signal 11", no leak found). Which test it
# hits depends on the heap's layout: the PoCL worker threads' TLS here (docs/reliability.md).
export ASAN_OPTIONS="log_path=$reports/asan:detect_leaks=1:halt_on_error=1:exitcode=86:strict_string_checks=1:detect_stack_use_after_return=1:check_initialization_order=1:intercept_tls_get_addr=0"
export UBSAN_OPTIONS="log_path=$reports/ubsan:print_stacktrace=1:halt_on_error=1:exitcode=87"
export LSAN_OPTIONS="suppressions=$PWD/scripts/sanitize.supp:print_suppressions=0"
export POCL_MAX_PTHREAD_COUNT=${POCL_MAX_PTHREAD_COUNT:-$(nproc)}
status=0
ctest --test-dir "$build" --output-on-failure -j"$(nproc)" --timeout 900 "$@" || status=$?
if [ -n "$(ls -A "$reports")" ]; then
  echo "sanitizer reports:" >&2
  for f in "$reports"/*; do echo "== $f" >&2; head -60 "$f" >&2; done
  exit 1
fi
[ "$status" -eq 0 ] && echo "sanitizers: no reports" >&2
exit "$status"
