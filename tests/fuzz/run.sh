#!/usr/bin/env bash
# run.sh [SECONDS] -- builds the libFuzzer harnesses with clang (ASan + UBSan) in build-fuzz/ and
# fuzzes each one in turn for SECONDS (default 60), one fuzzing process at a time, starting from
# the seed corpus and the regression inputs. Exits non-zero on any finding; the finding's input is
# kept in build-fuzz/findings/<harness>/ and printed as the C call sequence it ran. Installs clang
# and its libFuzzer runtime (Debian: clang, libclang-rt-<version>-dev) when they are missing.
# Environment: MRC_FUZZ_IGNORE=id,... (oracles to report without stopping, see fuzz_common.h),
# FUZZ_HARNESSES="mra net ode opt" (which to run), FUZZ_BUILD (build folder), FUZZ_SEED (libFuzzer's
# -seed; default random) and FUZZ_RUNS="mra:600 net:1500 ..." (a cap on each harness's executions:
# with a fixed seed and a cap reached before SECONDS, a run repeats exactly, as CI's does).
set -euo pipefail
seconds=${1:-60}
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
build=${FUZZ_BUILD:-$root/build-fuzz}
harnesses=${FUZZ_HARNESSES:-"mra net ode opt"}

have_libfuzzer() {
  command -v clang >/dev/null 2>&1 || return 1
  echo 'int LLVMFuzzerTestOneInput(const unsigned char *d, unsigned long n) { (void)d; (void)n; return 0; }' |
    clang -x c -fsanitize=fuzzer - -o /dev/null >/dev/null 2>&1
}
if ! have_libfuzzer; then
  echo "run.sh: installing clang and its libFuzzer runtime" >&2
  sudo=""
  [ "$(id -u)" -ne 0 ] && sudo=sudo
  $sudo apt-get update -qq
  $sudo apt-get install -y -qq clang >/dev/null
  ver=$(clang --version | sed -n 's/.*clang version \([0-9]*\).*/\1/p' | head -1)
  $sudo apt-get install -y -qq "libclang-rt-$ver-dev" >/dev/null 2>&1 || true
  have_libfuzzer || { echo "run.sh: clang cannot link -fsanitize=fuzzer" >&2; exit 2; }
fi

CC=clang cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DMRC_FUZZ=ON -DMRC_BUILD_EXAMPLES=OFF >/dev/null
targets=""
for h in $harnesses; do targets="$targets fuzz_$h fuzz_replay_$h"; done
cmake --build "$build" -j2 --target $targets >/dev/null

status=0
for h in $harnesses; do
  work="$build/corpus/$h"
  findings="$build/findings/$h"
  mkdir -p "$work" "$findings"
  rm -f "$findings"/* # only this run's findings are reported
  seeds=()
  for d in "$here/corpus/$h" "$here/regress/$h"; do [ -d "$d" ] && seeds+=("$d"); done
  echo "== fuzz_$h: ${seconds}s"
  log="$build/fuzz_$h.log"
  extra=()
  [ -n "${FUZZ_SEED:-}" ] && extra+=("-seed=$FUZZ_SEED")
  for cap in ${FUZZ_RUNS:-}; do [ "${cap%%:*}" = "$h" ] && extra+=("-runs=${cap#*:}"); done
  set +e
  "$build/tests/fuzz/fuzz_$h" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 "${extra[@]}" \
    -artifact_prefix="$findings/" "$work" "${seeds[@]}" >"$log" 2>&1
  rc=$?
  set -e
  grep -E '^#[0-9]+.*(DONE|pulse)|stat::number_of_executed_units|stat::peak_rss' "$log" | tail -3 || true
  if [ $rc -ne 0 ]; then
    status=1
    echo "fuzz_$h: FINDING (exit $rc); log $log" >&2
    for f in "$findings"/*; do
      [ -f "$f" ] || continue
      echo "--- input $f, as the C calls it runs:" >&2
      MRC_FUZZ_PRINT=1 "$build/tests/fuzz/fuzz_replay_$h" "$f" >&2 || true
      grep -m1 -E '^ORACLE|ERROR: (Address|Undefined|libFuzzer)|runtime error' "$log" >&2 || true
    done
  fi
done
exit $status
