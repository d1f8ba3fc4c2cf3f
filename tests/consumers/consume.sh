#!/usr/bin/env bash
# consume.sh -- the consumer tests: each mode does what a user of mrcrash types, in a fresh
# directory outside the source tree, and runs the program it built.
#   consume.sh install  BUILD PREFIX [CONFIG]   cmake --install BUILD into a fresh PREFIX
#   consume.sh pkgconfig PREFIX                  C program, shared library, via pkg-config
#   consume.sh static    PREFIX                  C program linked fully static, pkg-config --static
#   consume.sh cmake     PREFIX                  C++17 program via find_package(mrcrash 1 CONFIG)
#   consume.sh subdir    SOURCE_DIR              C program, mrcrash built by add_subdirectory()
#   consume.sh dropin    AMALGAMATION_DIR REFERENCE
#                        compiles dropin.c with the generated mrcrash.c/mrcrash.h alone
#                        (cc -std=c99 -pedantic) and compares its output with REFERENCE's, the
#                        same program linked to the library build
#   consume.sh clean     PREFIX                  removes PREFIX
# Tools come from the environment: CC, CXX, CMAKE (default cmake), PKG_CONFIG (default pkg-config);
# the cmake mode also needs MRC_NEWER_MINOR, the next minor version (which it must refuse).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
mode="$1"
shift
CC="${CC:-cc}"
CXX="${CXX:-c++}"
CMAKE="${CMAKE:-cmake}"
PKG_CONFIG="${PKG_CONFIG:-pkg-config}"

work="$(mktemp -d "${TMPDIR:-/tmp}/mrcrash-consumer.XXXXXX")"
trap 'rm -rf "$work"' EXIT

fail() { echo "consume.sh $mode: $*" >&2; exit 1; }

# The directory holding mrcrash.pc under PREFIX (lib, lib64 or lib/<multiarch>).
pc_dir() {
  local pc
  pc="$(find "$1" -name mrcrash.pc -path '*/pkgconfig/*' | head -n 1)"
  [ -n "$pc" ] || fail "no mrcrash.pc under $1"
  dirname "$pc"
}

# Runs a consumer program and checks the line it prints.
run_consumer() {
  local out
  out="$("$@")" || fail "$1 exited with $?"
  echo "$out"
  case "$out" in *"consumer ok"*) ;; *) fail "unexpected output from $1: $out" ;; esac
}

case "$mode" in
install)
  build="$1" prefix="$2" config="${3:-Release}"
  rm -rf "$prefix"
  # cmake --install rewrites BUILD/install_manifest.txt; keep a real install's manifest intact.
  manifest="$build/install_manifest.txt"
  [ -f "$manifest" ] && cp -p "$manifest" "$work/manifest"
  "$CMAKE" --install "$build" --prefix "$prefix" --config "$config"
  if [ -f "$work/manifest" ]; then mv -f "$work/manifest" "$manifest"; else rm -f "$manifest"; fi
  for f in include/mrcrash.h; do [ -f "$prefix/$f" ] || fail "missing $f"; done
  ls "$prefix"/lib*/libmrcrash.so.* "$prefix"/lib*/libmrcrash.a >/dev/null 2>&1 ||
    ls "$prefix"/lib/*/libmrcrash.so.* "$prefix"/lib/*/libmrcrash.a >/dev/null ||
    fail "shared or static library missing under $prefix"
  [ -n "$(find "$prefix" -name mrcrashConfigVersion.cmake)" ] || fail "CMake package missing"
  pc_dir "$prefix" >/dev/null
  ;;

pkgconfig)
  prefix="$1"
  export PKG_CONFIG_PATH
  PKG_CONFIG_PATH="$(pc_dir "$prefix")"
  cp "$here/consumer.c" "$work/"
  cd "$work"
  # shellcheck disable=SC2046
  "$CC" -std=c99 -Wall -Wextra -Wpedantic -Werror -o consumer consumer.c \
    $("$PKG_CONFIG" --cflags --libs mrcrash) -lm
  libdir="$("$PKG_CONFIG" --variable=libdir mrcrash)"
  # the program must load the installed shared library: nothing else is on its search path
  export LD_LIBRARY_PATH="$libdir"
  # (outputs are captured before grep: grep -q may stop reading early, and under pipefail the
  # writer's broken pipe would then fail the pipeline whatever grep found)
  loaded="$(ldd ./consumer)"
  grep -q "libmrcrash.so.[0-9]* => $libdir/" <<<"$loaded" ||
    fail "consumer does not load libmrcrash from $libdir: $loaded"
  run_consumer ./consumer
  ;;

static)
  prefix="$1"
  export PKG_CONFIG_PATH
  PKG_CONFIG_PATH="$(pc_dir "$prefix")"
  cp "$here/consumer.c" "$work/"
  cd "$work"
  # shellcheck disable=SC2046
  "$CC" -std=c99 -Wall -Wextra -Wpedantic -Werror -static -o consumer consumer.c \
    $("$PKG_CONFIG" --static --cflags --libs mrcrash)
  dynamic="$(readelf -d consumer 2>&1)"
  if grep -q NEEDED <<<"$dynamic"; then
    fail "the static consumer needs shared libraries: $dynamic"
  fi
  run_consumer ./consumer
  ;;

cmake)
  prefix="$1"
  : "${MRC_NEWER_MINOR:?set MRC_NEWER_MINOR to the next minor version, e.g. 1.1}"
  cp -r "$here/cmake" "$work/src"
  "$CMAKE" -S "$work/src" -B "$work/build" -DCMAKE_PREFIX_PATH="$prefix" \
    -DCMAKE_CXX_COMPILER="$CXX" -DCMAKE_BUILD_TYPE=Release
  "$CMAKE" --build "$work/build"
  run_consumer "$work/build/consumer_shared"
  run_consumer "$work/build/consumer_static"
  # SameMajorVersion: 1.x answers a request for 1 (above) and refuses 2, 0.9 and newer minors
  for want in 2 0.9 "$MRC_NEWER_MINOR"; do
    if "$CMAKE" -S "$work/src" -B "$work/build-$want" -DCMAKE_PREFIX_PATH="$prefix" \
      -DCMAKE_CXX_COMPILER="$CXX" -DMRC_REQUEST="$want" >"$work/log-$want" 2>&1; then
      fail "find_package(mrcrash $want) accepted the installed version"
    fi
    grep -q "compatible with requested version" "$work/log-$want" ||
      fail "find_package(mrcrash $want) failed for another reason: $(cat "$work/log-$want")"
  done
  echo "find_package(mrcrash 2 / 0.9 / $MRC_NEWER_MINOR) refused as expected"
  ;;

subdir)
  source_dir="$1"
  cp -r "$here/subdir" "$work/src"
  cp "$here/consumer.c" "$work/src/"
  "$CMAKE" -S "$work/src" -B "$work/build" -DMRCRASH_SOURCE_DIR="$source_dir" -DCMAKE_C_COMPILER="$CC" \
    -DCMAKE_BUILD_TYPE=Release
  "$CMAKE" --build "$work/build" --target consumer
  run_consumer "$work/build/consumer"
  ;;

dropin)
  amalgamation="$1" reference="$2"
  cp "$amalgamation/mrcrash.c" "$amalgamation/mrcrash.h" "$here/dropin.c" "$work/"
  cd "$work"
  "$CC" -std=c99 -pedantic -Wall -Wextra -Werror -o dropin dropin.c mrcrash.c -lm
  ./dropin >dropin.out || fail "the drop-in build exited with $?"
  "$reference" >library.out || fail "the library build exited with $?"
  if ! cmp -s dropin.out library.out; then
    diff library.out dropin.out >&2 || true
    fail "the drop-in build prints other numbers than the library build"
  fi
  echo "drop-in build and library build print the same $(wc -l <dropin.out) lines"
  ;;

clean)
  rm -rf "$1"
  ;;

*)
  fail "unknown mode"
  ;;
esac
