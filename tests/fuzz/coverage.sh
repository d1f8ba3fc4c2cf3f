#!/usr/bin/env bash
# coverage.sh [CORPUS_ROOT] -- line coverage of src/*.c reached by the fuzz inputs: builds each
# harness's replay driver with clang's source-based coverage (-fprofile-instr-generate
# -fcoverage-mapping) in build-fuzz-cov/, replays the seed corpus, the regression inputs and, when
# given, CORPUS_ROOT/<harness>/ (e.g. build-fuzz/corpus after tests/fuzz/run.sh), and prints
# llvm-cov's report per source file. Oracles report without stopping here (MRC_FUZZ_IGNORE), so a
# pending defect does not cut a replay short.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
extra=${1:-}
out=${FUZZ_COV_BUILD:-$root/build-fuzz-cov}
mkdir -p "$out"
rm -f "$out"/*.profraw
# every quoted lower-case word of the harnesses: the oracle ids among them (the rest is harmless)
ids=$(grep -oh '"[a-z_]\+"' "$here"/fuzz_*.c | tr -d '"' | sort -u | paste -sd, -)
objects=()
for h in mra net ode opt; do
  clang -std=c99 -O1 -g -fprofile-instr-generate -fcoverage-mapping -I"$root/include" \
    "$here/replay.c" "$here/fuzz_$h.c" "$here/fuzz_common.c" "$root"/src/*.c -lm -o "$out/cov_$h"
  dirs=("$here/corpus/$h")
  [ -d "$here/regress/$h" ] && dirs+=("$here/regress/$h")
  [ -n "$extra" ] && [ -d "$extra/$h" ] && dirs+=("$extra/$h")
  LLVM_PROFILE_FILE="$out/$h.profraw" MRC_FUZZ_IGNORE="$ids" \
    "$out/cov_$h" "${dirs[@]}" >"$out/$h.log" 2>&1 || true
  tail -1 "$out/$h.log"
  objects+=(-object "$out/cov_$h")
done
llvm-profdata merge -o "$out/all.profdata" "$out"/*.profraw
# the first binary is named plainly, the others with -object (llvm-cov's form for several)
llvm-cov report "$out/cov_mra" "${objects[@]:2}" -instr-profile="$out/all.profdata" "$root"/src/*.c
