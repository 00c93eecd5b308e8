#!/usr/bin/env bash
# test_build_types.sh SOURCE_DIR WORK_DIR: every CMake build type compiles the tool (common/,
# sim/, host/, cilium) with warnings as errors, once each, gcc and clang taking turns; the
# presets cover the rest (host: gcc RelWithDebInfo, asan: clang Debug, every target).
set -euo pipefail
src=$1
work=$2
mkdir -p "$work"
fail=0
for combo in gcc:Debug clang:Release gcc:MinSizeRel clang:RelWithDebInfo gcc:Release; do
  cc=${combo%%:*}
  type=${combo#*:}
  dir=$work/$cc-$type
  if ! command -v "$cc" >/dev/null; then
    echo "FAIL: $cc not installed"
    fail=1
    continue
  fi
  if cmake -S "$src" -B "$dir" -G Ninja -DCMAKE_C_COMPILER="$cc" -DCMAKE_BUILD_TYPE="$type" \
    -DCILIUM_WERROR=ON >"$dir.log" 2>&1 &&
    cmake --build "$dir" --target cilium -j 2 >>"$dir.log" 2>&1; then
    echo "ok: $cc $type"
  else
    echo "FAIL: $cc $type"
    grep -E "error|warning" "$dir.log" | head -20
    fail=1
  fi
done
exit $fail
